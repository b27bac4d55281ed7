#pragma once
/// @file controls.hpp
/// OpenSim ControlSet files (the controls .xml that ForwardTool's ControlSetController reads,
/// e.g. StaticOptimization's or CMC's *_controls.xml): piecewise-linear (or piecewise-constant)
/// controls of time, ControlLinear, evaluated as OpenSim's ControlLinear::getControlValue does.
#include <string>
#include <vector>

namespace neuromech {

/// One OpenSim ControlLinear: value nodes (t, value) of one actuator's control. Only the value
/// nodes (<x_nodes>) are read; <min_nodes>/<max_nodes> bound optimizers, not simulations.
struct ControlLinearSpec {
    std::string name;            ///< e.g. "TRIlong.excitation" or "TRIlong"
    bool isModelControl = true;  ///< is_model_control
    bool extrapolate = true;     ///< extrapolate: linear beyond the first/last node
    bool useSteps = false;       ///< use_steps: piecewise constant on (t_i, t_{i+1}]
    double defaultMin = 0.02;    ///< default_min (informational; not applied)
    double defaultMax = 1.0;     ///< default_max (informational; not applied)
    std::vector<double> times;   ///< node times [s], non-decreasing
    std::vector<double> values;  ///< node values (excitation, dimensionless)
    int line = 0;                ///< line of the element in the file
};

/// A whole ControlSet file.
struct ControlSetSpec {
    std::string name;
    std::string sourceFile;
    std::vector<ControlLinearSpec> controls;
};

/// Reads a ControlSet .xml. Errors (std::invalid_argument) name the file, line and control: XML
/// errors, no <ControlSet>, an element other than ControlLinear, a node without <t> or
/// <value>, non-numeric values, node times that decrease, a control without value nodes.
ControlSetSpec readControls(const std::string& path);
/// Same, from text; `sourceName` is used in messages.
ControlSetSpec readControlsString(const std::string& xml, const std::string& sourceName);

/// The control's value at time t [s], as OpenSim's ControlLinear::getControlValue: linear
/// interpolation between the nodes around t (with use_steps: the value of node i+1 on
/// (t_i, t_{i+1}], of node i at t_i exactly); before the first or after the last node, linear
/// extrapolation of the first or last two nodes when extrapolate (and not use_steps), otherwise
/// the end value. Two nodes at the same time give the earlier node's value (OpenSim divides by
/// zero there). Requires at least one node.
double calcControlValue(const ControlLinearSpec& control, double t);

}  // namespace neuromech
