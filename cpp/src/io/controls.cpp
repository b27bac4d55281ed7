#include "neuromech/io/controls.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <pugixml.hpp>

#include "neuromech/core/error.hpp"
#include "text_lines.hpp"

namespace neuromech {

using namespace detail;

ControlSetSpec readControlsString(const std::string& xml, const std::string& source) {
    std::vector<size_t> newlines;
    for (size_t i = 0; i < xml.size(); ++i)
        if (xml[i] == '\n') newlines.push_back(i);
    auto lineOf = [&](ptrdiff_t off) {
        return static_cast<int>(std::upper_bound(newlines.begin(), newlines.end(),
                                                 static_cast<size_t>(std::max<ptrdiff_t>(0, off))) -
                                newlines.begin()) +
               1;
    };
    pugi::xml_document doc;
    pugi::xml_parse_result res = doc.load_buffer(xml.data(), xml.size());
    if (!res) fail(source, ":", lineOf(res.offset), ": XML parse error: ", res.description());
    pugi::xml_node root = doc.document_element();
    pugi::xml_node set = std::string(root.name()) == "ControlSet" ? root : root.child("ControlSet");
    if (!set)
        fail(source, ":", lineOf(root.offset_debug()), ": expected a <ControlSet> element, found <",
             root.name(), ">");
    ControlSetSpec s;
    s.sourceFile = source;
    s.name = set.attribute("name").value();
    pugi::xml_node objs = set.child("objects") ? set.child("objects") : set;
    for (pugi::xml_node c : objs.children()) {
        if (c.type() != pugi::node_element) continue;
        const int ln = lineOf(c.offset_debug());
        if (std::string(c.name()) != "ControlLinear")
            fail(source, ":", ln, ": unsupported control <", c.name(),
                 "> in ControlSet; expected <ControlLinear>");
        ControlLinearSpec cl;
        cl.name = c.attribute("name").value();
        cl.line = ln;
        const std::string who = message(source, ":", ln, ": ControlLinear '", cl.name, "'");
        if (cl.name.empty()) fail(who, " has no name");
        for (const ControlLinearSpec& o : s.controls)
            if (o.name == cl.name) fail(who, " repeats the control of line ", o.line);
        auto flag = [&](const char* key, bool& out) {
            pugi::xml_node n = c.child(key);
            if (!n) return;
            const std::string v = trim(n.text().get());
            if (v == "true")
                out = true;
            else if (v == "false")
                out = false;
            else
                fail(who, ": <", key, "> must be true or false, found '", v, "'");
        };
        auto number = [&](pugi::xml_node n, const char* key) {
            return parseNumber(trim(n.text().get()), source, lineOf(n.offset_debug()), key, false);
        };
        flag("is_model_control", cl.isModelControl);
        flag("extrapolate", cl.extrapolate);
        flag("use_steps", cl.useSteps);
        if (pugi::xml_node n = c.child("default_min")) cl.defaultMin = number(n, "default_min");
        if (pugi::xml_node n = c.child("default_max")) cl.defaultMax = number(n, "default_max");
        for (pugi::xml_node node : c.child("x_nodes").children("ControlLinearNode")) {
            pugi::xml_node t = node.child("t"), v = node.child("value");
            if (!t || !v)
                fail(who, ": the ControlLinearNode at line ", lineOf(node.offset_debug()),
                     " needs <t> and <value>");
            const double tv = number(t, "t");
            if (!cl.times.empty() && tv < cl.times.back())
                fail(who, ": node times must not decrease; line ", lineOf(t.offset_debug()),
                     " has t = ", tv, " after t = ", cl.times.back());
            cl.times.push_back(tv);
            cl.values.push_back(number(v, "value"));
        }
        if (cl.times.empty()) fail(who, " has no <x_nodes> value nodes");
        s.controls.push_back(std::move(cl));
    }
    return s;
}

ControlSetSpec readControls(const std::string& path) {
    return readControlsString(readTextFile(path, "controls file"), path);
}

namespace {
// OpenSim's ControlLinear::Interpolate, with equal times giving the first value.
double interpolate(double t1, double v1, double t2, double v2, double t) {
    const double dt = t2 - t1;
    if (dt == 0.0) return v1;
    return v1 + (v2 - v1) / dt * (t - t1);
}
}  // namespace

double calcControlValue(const ControlLinearSpec& c, double t) {
    const int n = static_cast<int>(c.times.size());
    if (n == 0) fail("control '", c.name, "' has no nodes");
    // i: the last node with t_i <= t (OpenSim's searchBinary), -1 before the first node.
    const int i =
        static_cast<int>(std::upper_bound(c.times.begin(), c.times.end(), t) - c.times.begin()) - 1;
    const bool linearEnds = !c.useSteps && c.extrapolate && n > 1;
    if (i < 0)
        return linearEnds ? interpolate(c.times[0], c.values[0], c.times[1], c.values[1], t)
                          : c.values[0];
    if (i >= n - 1)
        return linearEnds ? interpolate(c.times[n - 2], c.values[n - 2], c.times[n - 1],
                                        c.values[n - 1], t)
                          : c.values[n - 1];
    if (!c.useSteps)
        return interpolate(c.times[i], c.values[i], c.times[i + 1], c.values[i + 1], t);
    return t == c.times[i] ? c.values[i] : c.values[i + 1];
}

}  // namespace neuromech
