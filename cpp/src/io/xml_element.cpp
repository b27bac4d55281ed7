#include "neuromech/io/xml_element.hpp"

#include <cmath>
#include <cstdlib>
#include <sstream>

#include "neuromech/core/error.hpp"

namespace neuromech {

std::string trimBlanks(const std::string& s) {
    const auto b = s.find_first_not_of(" \t\r\n");
    if (b == std::string::npos) return "";
    return s.substr(b, s.find_last_not_of(" \t\r\n") - b + 1);
}

double parseXmlNumber(const std::string& text, const std::string& where, const char* tag) {
    char* end = nullptr;
    const double v = std::strtod(text.c_str(), &end);
    if (end == text.c_str() || *end) fail(where, ": <", tag, "> holds '", text, "', not a number");
    if (!std::isfinite(v)) fail(where, ": <", tag, "> must be finite, found ", text);
    return v;
}

std::string XmlElement::text(const char* tag) const {
    pugi::xml_node n = node.child(tag);
    return n ? trimBlanks(n.text().get()) : std::string();
}

double XmlElement::number(const char* tag, double def) const {
    const std::string t = text(tag);
    return t.empty() ? def : parseXmlNumber(t, where, tag);
}

Eigen::Vector3d XmlElement::vec3(const char* tag) const {
    const std::string t = text(tag);
    if (t.empty()) return Eigen::Vector3d::Zero();
    std::istringstream is(t);
    Eigen::Vector3d v;
    if (!(is >> v.x() >> v.y() >> v.z()))
        fail(where, ": <", tag, "> holds '", t, "', not three numbers");
    return v;
}

bool XmlElement::flag(const char* tag, bool def) const {
    const std::string t = text(tag);
    if (t.empty()) return def;
    return t == "true" || t == "1";
}

XmlElement parseRawElement(pugi::xml_document& doc, const RawElementSpec& raw,
                           const ModelSpec& spec) {
    const std::string where = message(spec.sourceFile.empty() ? "<model>" : spec.sourceFile, ":",
                                      raw.line, ": ", raw.type, " '", raw.name, "'");
    if (!doc.load_string(raw.xml.c_str())) fail(where, ": cannot parse the element's XML");
    return XmlElement{doc.document_element(), where};
}

}  // namespace neuromech
