#include "neuromech/io/external_loads.hpp"

#include <algorithm>
#include <pugixml.hpp>

#include "neuromech/core/error.hpp"
#include "text_lines.hpp"

namespace neuromech {

using namespace detail;

ExternalLoadsSpec readExternalLoadsString(const std::string& xml, const std::string& source) {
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
    pugi::xml_node loads =
        std::string(root.name()) == "ExternalLoads" ? root : root.child("ExternalLoads");
    if (!loads)
        fail(source, ":", lineOf(root.offset_debug()),
             ": expected an <ExternalLoads> element, found <", root.name(), ">");
    ExternalLoadsSpec s;
    s.sourceFile = source;
    s.name = loads.attribute("name").value();
    s.dataFile = trim(loads.child("datafile").text().get());
    s.kinematicsFile = trim(loads.child("external_loads_model_kinematics_file").text().get());
    if (pugi::xml_node lp = loads.child("lowpass_cutoff_frequency_for_load_kinematics"))
        s.lowpassCutoffForLoadKinematics =
            parseNumber(trim(lp.text().get()), source, lineOf(lp.offset_debug()),
                        "lowpass_cutoff_frequency_for_load_kinematics", false);
    const auto slash = source.find_last_of('/');
    s.resolvedDataFile = (s.dataFile.empty() || s.dataFile[0] == '/' || slash == std::string::npos)
                             ? s.dataFile
                             : source.substr(0, slash + 1) + s.dataFile;
    pugi::xml_node objs = loads.child("objects") ? loads.child("objects") : loads;
    for (pugi::xml_node f : objs.children()) {
        if (f.type() != pugi::node_element) continue;
        const int ln = lineOf(f.offset_debug());
        if (std::string(f.name()) != "ExternalForce")
            fail(source, ":", ln, ": unknown element <", f.name(),
                 "> in ExternalLoads; expected <ExternalForce>");
        ExternalForceSpec e;
        e.name = f.attribute("name").value();
        e.line = ln;
        auto text = [&](const char* k) { return trim(f.child(k).text().get()); };
        e.appliedToBody = text("applied_to_body");
        if (e.appliedToBody.empty())
            fail(source, ":", ln, ": ExternalForce '", e.name, "' has no <applied_to_body>");
        if (!text("force_expressed_in_body").empty())
            e.forceExpressedIn = text("force_expressed_in_body");
        if (!text("point_expressed_in_body").empty())
            e.pointExpressedIn = text("point_expressed_in_body");
        e.forceIdentifier = text("force_identifier");
        e.pointIdentifier = text("point_identifier");
        e.torqueIdentifier = text("torque_identifier");
        e.dataSourceName = text("data_source_name");
        std::string dis = text("isDisabled");
        std::string app = text("appliesForce");
        e.disabled = dis == "true" || app == "false";
        if (e.forceIdentifier.empty() && e.torqueIdentifier.empty())
            fail(source, ":", ln, ": ExternalForce '", e.name,
                 "' has neither a force_identifier nor a torque_identifier");
        s.forces.push_back(e);
    }
    return s;
}

ExternalLoadsSpec readExternalLoads(const std::string& path) {
    return readExternalLoadsString(readTextFile(path, "external loads file"), path);
}

}  // namespace neuromech
