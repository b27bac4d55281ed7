#pragma once
/// @file xml_element.hpp
/// Property access on one raw .osim element (a RawElementSpec's XML, which the modules that build
/// it parse: contact, muscles, passive coordinate forces): trimmed text, numbers, 3-vectors and
/// flags, with "file:line: Type 'name'" in every error (std::invalid_argument).
#include <Eigen/Core>
#include <pugixml.hpp>
#include <string>

#include "neuromech/multibody/model_spec.hpp"

namespace neuromech {

/// `s` without leading and trailing blanks (spaces, tabs, line ends).
std::string trimBlanks(const std::string& s);

/// The number in `text` (all of it; finite), or std::invalid_argument "<where>: <tag> holds
/// '<text>', not a number" / "must be finite".
double parseXmlNumber(const std::string& text, const std::string& where, const char* tag);

/// One element's properties (its child elements' text).
struct XmlElement {
    pugi::xml_node node;
    std::string where;  ///< "file:line: Type 'name'", the prefix of every error

    /// The child's trimmed text, or "" when it is absent or empty (OpenSim writes unset
    /// optional properties as empty elements).
    std::string text(const char* tag) const;
    /// The child's number, or `def` when it is absent or empty.
    double number(const char* tag, double def) const;
    /// The child's three numbers, or zero when it is absent or empty.
    Eigen::Vector3d vec3(const char* tag) const;
    /// The child's flag ("true" or "1"), or `def` when it is absent or empty.
    bool flag(const char* tag, bool def) const;
    /// Whether the element says it applies no force (appliesForce false or isDisabled true).
    bool disabled() const { return flag("isDisabled", false) || !flag("appliesForce", true); }
};

/// Parses `raw`'s XML into `doc` (which must outlive the result) and returns its element, with
/// `where` naming spec's source file, the element's line, type and name.
XmlElement parseRawElement(pugi::xml_document& doc, const RawElementSpec& raw,
                           const ModelSpec& spec);

}  // namespace neuromech
