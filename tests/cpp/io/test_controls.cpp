// OpenSim ControlSet files: parsing, OpenSim's ControlLinear interpolation rules, errors.
#include <gtest/gtest.h>

#include <cmath>

#include "../test_support.hpp"
#include "neuromech/io/controls.hpp"

using namespace neuromech;

namespace {
const char* kTwoControls = R"(<?xml version="1.0"?>
<ControlSet name="cs">
  <objects>
    <ControlLinear name="a.excitation">
      <extrapolate> true </extrapolate>
      <use_steps> false </use_steps>
      <x_nodes>
        <ControlLinearNode><t> 0.0 </t><value> 0.1 </value></ControlLinearNode>
        <ControlLinearNode><t> 1.0 </t><value> 0.5 </value></ControlLinearNode>
        <ControlLinearNode><t> 3.0 </t><value> 0.3 </value></ControlLinearNode>
      </x_nodes>
    </ControlLinear>
    <ControlLinear name="b">
      <extrapolate> false </extrapolate>
      <use_steps> true </use_steps>
      <x_nodes>
        <ControlLinearNode><t> 0.0 </t><value> 0.2 </value></ControlLinearNode>
        <ControlLinearNode><t> 1.0 </t><value> 0.7 </value></ControlLinearNode>
      </x_nodes>
    </ControlLinear>
  </objects>
</ControlSet>)";
}  // namespace

TEST(Controls, LinearInterpolationAndExtrapolationAsOpenSim) {
    const ControlSetSpec s = readControlsString(kTwoControls, "inline.xml");
    ASSERT_EQ(s.controls.size(), 2u);
    const ControlLinearSpec& a = s.controls[0];
    EXPECT_EQ(a.name, "a.excitation");
    EXPECT_EQ(a.line, 4);
    // Between nodes: the line through the neighbours.
    EXPECT_NEAR(calcControlValue(a, 0.25), 0.1 + 0.4 * 0.25, 1e-15);
    EXPECT_NEAR(calcControlValue(a, 2.0), 0.5 - 0.1 * 1.0, 1e-15);
    EXPECT_DOUBLE_EQ(calcControlValue(a, 1.0), 0.5);
    // Extrapolated with the first and last two nodes.
    EXPECT_NEAR(calcControlValue(a, -0.5), 0.1 - 0.4 * 0.5, 1e-15);
    EXPECT_NEAR(calcControlValue(a, 4.0), 0.3 - 0.1, 1e-15);
}

TEST(Controls, StepsHoldTheNextValueOnHalfOpenIntervals) {
    const ControlLinearSpec b = readControlsString(kTwoControls, "inline.xml").controls[1];
    EXPECT_DOUBLE_EQ(calcControlValue(b, 0.0), 0.2);  // at t_0: its own value
    EXPECT_DOUBLE_EQ(calcControlValue(b, 0.5), 0.7);  // (t_0, t_1]: value of t_1
    EXPECT_DOUBLE_EQ(calcControlValue(b, 1.0), 0.7);
    EXPECT_DOUBLE_EQ(calcControlValue(b, -1.0), 0.2);  // no extrapolation with steps
    EXPECT_DOUBLE_EQ(calcControlValue(b, 9.0), 0.7);
}

TEST(Controls, ReadsArm26StaticOptimizationControls) {
    const std::string path = test::opensimFile("arm26/arm26_StaticOptimization_controls.xml");
    if (!test::fileExists(path)) {
        if (test::runningInCI()) FAIL() << "missing " << path;
        GTEST_SKIP() << "missing " << path;
    }
    const ControlSetSpec s = readControls(path);
    ASSERT_EQ(s.controls.size(), 6u);
    EXPECT_EQ(s.controls[0].name, "TRIlong.excitation");
    size_t nodes = 0;
    for (const ControlLinearSpec& c : s.controls) {
        nodes += c.times.size();
        // At each node the control is the node's value.
        for (size_t k = 0; k < c.times.size(); k += 37)
            EXPECT_DOUBLE_EQ(calcControlValue(c, c.times[k]), c.values[k]);
    }
    EXPECT_EQ(nodes,
              726u);  // every ControlLinearNode of the file (its min/max node lists are empty)
}

TEST(Controls, BadFilesNameFileLineAndControl) {
    auto msg = [](const std::string& xml) {
        return test::thrownMessage<std::invalid_argument>(
            [&] { readControlsString(xml, "bad.xml"); });
    };
    EXPECT_CONTAINS(
        msg("<ControlSet><objects><ControlLinear name=\"m\"><x_nodes>"
            "<ControlLinearNode><t>1</t></ControlLinearNode></x_nodes></ControlLinear></objects>"
            "</ControlSet>"),
        "ControlLinear 'm': the ControlLinearNode at line 1 needs <t> and <value>");
    EXPECT_CONTAINS(msg("<ControlSet><objects>\n<ControlLinear name=\"m\"><x_nodes>"
                        "<ControlLinearNode><t>1</t><value>0</value></ControlLinearNode>"
                        "<ControlLinearNode><t>0.5</t><value>0</value></ControlLinearNode>"
                        "</x_nodes></ControlLinear></objects></ControlSet>"),
                    "bad.xml:2: ControlLinear 'm': node times must not decrease");
    EXPECT_CONTAINS(msg("<ControlSet><objects><ControlLinear name=\"m\"><x_nodes>"
                        "<ControlLinearNode><t>x</t><value>0</value></ControlLinearNode>"
                        "</x_nodes></ControlLinear></objects></ControlSet>"),
                    "column 't' holds 'x', which is not a number");
    EXPECT_CONTAINS(msg("<ControlSet><objects><ControlLinear name=\"m\"/></objects></ControlSet>"),
                    "ControlLinear 'm' has no <x_nodes> value nodes");
    EXPECT_CONTAINS(
        msg("<ControlSet><objects><ControlConstant name=\"m\"/></objects></ControlSet>"),
        "unsupported control <ControlConstant>");
    EXPECT_CONTAINS(msg("<Model/>"), "expected a <ControlSet> element");
}
