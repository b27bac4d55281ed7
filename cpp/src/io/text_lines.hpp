#pragma once
// Line-oriented text helpers shared by the storage and trc readers (private to io/).
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "neuromech/core/error.hpp"

namespace neuromech::detail {

inline std::string readTextFile(const std::string& path, const char* what) {
    std::ifstream in(path, std::ios::binary);
    if (!in) fail("cannot open ", what, " '", path, "'");
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

inline std::vector<std::string> splitLines(const std::string& text) {
    std::vector<std::string> lines;
    std::string cur;
    for (char c : text) {
        if (c == '\n') {
            if (!cur.empty() && cur.back() == '\r') cur.pop_back();
            lines.push_back(cur);
            cur.clear();
        } else {
            cur += c;
        }
    }
    if (!cur.empty()) {
        if (cur.back() == '\r') cur.pop_back();
        lines.push_back(cur);
    }
    return lines;
}

inline std::string trim(const std::string& s) {
    const auto b = s.find_first_not_of(" \t\r\n");
    if (b == std::string::npos) return "";
    return s.substr(b, s.find_last_not_of(" \t\r\n") - b + 1);
}

// Fields separated by tabs (keeping empty fields), or by white space when there is no tab.
inline std::vector<std::string> splitFields(const std::string& line, bool keepEmpty) {
    std::vector<std::string> out;
    if (line.find('\t') != std::string::npos) {
        std::string cur;
        for (char c : line) {
            if (c == '\t') {
                out.push_back(trim(cur));
                cur.clear();
            } else {
                cur += c;
            }
        }
        out.push_back(trim(cur));
        if (!keepEmpty) {
            std::vector<std::string> ne;
            for (auto& f : out)
                if (!f.empty()) ne.push_back(f);
            return ne;
        }
        while (!out.empty() && out.back().empty()) out.pop_back();
        return out;
    }
    std::istringstream is(line);
    for (std::string f; is >> f;) out.push_back(f);
    return out;
}

// Parses a whole field as a number; blank -> NaN when allowBlank. Throws naming file and line.
inline double parseNumber(const std::string& field, const std::string& source, int line,
                          const std::string& column, bool allowBlank) {
    if (field.empty()) {
        if (allowBlank) return std::numeric_limits<double>::quiet_NaN();
        fail(source, ":", line, ": empty value in column '", column, "'");
    }
    char* end = nullptr;
    const double v = std::strtod(field.c_str(), &end);
    if (end == field.c_str() || *end != '\0')
        fail(source, ":", line, ": column '", column, "' holds '", field,
             "', which is not a number");
    return v;
}

}  // namespace neuromech::detail
