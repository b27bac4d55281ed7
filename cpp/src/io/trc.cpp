#include "neuromech/io/trc.hpp"

#include <cmath>
#include <fstream>

#include "text_lines.hpp"

namespace neuromech {

using namespace detail;

MarkerTable readTrcString(const std::string& text, const std::string& source) {
    MarkerTable mt;
    mt.table.sourceFile = source;
    const std::vector<std::string> lines = splitLines(text);
    if (lines.size() < 5)
        fail(source, ":", lines.size(), ": a .trc file needs at least 5 header lines, found ",
             lines.size());
    if (trim(lines[0]).rfind("PathFileType", 0) != 0)
        fail(source, ":1: expected 'PathFileType' on the first line of a .trc file, found '",
             trim(lines[0]).substr(0, 40), "'");
    // Lines 2 and 3: keys and values (DataRate, ..., NumMarkers, Units, ...).
    const auto keys = splitFields(lines[1], false), vals = splitFields(lines[2], false);
    if (keys.size() != vals.size())
        fail(source, ":3: ", vals.size(), " values for ", keys.size(), " header keys on line 2");
    int numMarkers = -1;
    for (size_t i = 0; i < keys.size(); ++i) {
        mt.table.metadata[keys[i]] = vals[i];
        if (keys[i] == "DataRate") mt.dataRate = parseNumber(vals[i], source, 3, "DataRate", false);
        if (keys[i] == "NumMarkers")
            numMarkers = static_cast<int>(parseNumber(vals[i], source, 3, "NumMarkers", false));
        if (keys[i] == "Units") mt.fileUnits = vals[i];
    }
    double scale = 1.0;
    if (mt.fileUnits == "mm")
        scale = 1e-3;
    else if (mt.fileUnits == "cm")
        scale = 1e-2;
    else if (mt.fileUnits != "m")
        fail(source, ":3: Units is '", mt.fileUnits, "'; expected mm, cm or m");
    // Line 4: Frame#, Time, then one name per marker (followed by two empty fields).
    const std::vector<std::string> names = splitFields(lines[3], false);
    if (names.size() < 2 || names[0] != "Frame#")
        fail(source, ":4: expected 'Frame#  Time  <marker names>'");
    mt.markers.assign(names.begin() + 2, names.end());
    if (numMarkers >= 0 && numMarkers != static_cast<int>(mt.markers.size()))
        mt.table.warnings.push_back(message(source, ": header says NumMarkers=", numMarkers,
                                            " but line 4 names ", mt.markers.size(),
                                            "; using the names"));
    for (const auto& m : mt.markers)
        for (const char* ax : {"_x", "_y", "_z"}) mt.table.labels.push_back(m + ax);
    const size_t nm = mt.markers.size();
    std::vector<double> values, times;
    std::vector<int> frames;
    for (size_t k = 5; k < lines.size(); ++k) {
        if (trim(lines[k]).empty()) continue;
        const int ln = static_cast<int>(k) + 1;
        std::vector<std::string> f = splitFields(lines[k], true);
        if (f.size() < 2) fail(source, ":", ln, ": expected a frame number and a time");
        // Trailing markers may be left out entirely (blank); more fields than markers is an error.
        if (f.size() > 2 + 3 * nm)
            fail(source, ":", ln, ": row has ", f.size(), " fields; expected at most ", 2 + 3 * nm);
        if ((f.size() - 2) % 3 != 0 && f.size() != 2 + 3 * nm)
            fail(source, ":", ln, ": row has ", f.size() - 2,
                 " coordinate fields; expected 3 per marker");
        f.resize(2 + 3 * nm);
        frames.push_back(static_cast<int>(parseNumber(f[0], source, ln, "Frame#", false)));
        const double t = parseNumber(f[1], source, ln, "Time", false);
        if (!times.empty() && !(t > times.back()))
            fail(source, ":", ln, ": time ", t, " does not increase (previous row: ", times.back(),
                 ")");
        times.push_back(t);
        for (size_t c = 0; c < 3 * nm; ++c)
            values.push_back(scale * parseNumber(f[2 + c], source, ln, mt.table.labels[c], true));
    }
    const int n = static_cast<int>(times.size());
    mt.table.time = Eigen::Map<Eigen::VectorXd>(times.data(), n);
    mt.table.data =
        Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
            values.data(), n, static_cast<int>(3 * nm));
    mt.frameNumbers = Eigen::Map<Eigen::VectorXi>(frames.data(), n);
    mt.table.inDegrees = 0;
    return mt;
}

MarkerTable readTrc(const std::string& path) {
    return readTrcString(readTextFile(path, "marker file"), path);
}

void writeTrc(const MarkerTable& mt, const std::string& path, const std::string& units) {
    double scale = 0;
    if (units == "mm")
        scale = 1e3;
    else if (units == "m")
        scale = 1.0;
    else
        fail("writeTrc: units must be 'mm' or 'm', got '", units, "'");
    const auto& t = mt.table;
    const size_t nm = mt.markers.size();
    if (t.data.cols() != static_cast<long>(3 * nm) || t.data.rows() != t.time.size())
        fail("writeTrc: data has shape (", t.data.rows(), ", ", t.data.cols(), "); expected (",
             t.time.size(), ", ", 3 * nm, ")");
    std::ofstream out(path);
    if (!out) fail("cannot write marker file '", path, "'");
    const std::string base = path.substr(path.find_last_of('/') + 1);
    double rate = mt.dataRate;
    if (rate <= 0 && t.time.size() > 1)
        rate = (t.time.size() - 1) / (t.time[t.time.size() - 1] - t.time[0]);
    out.precision(10);
    out << "PathFileType\t4\t(X/Y/Z)\t" << base << "\n";
    out << "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tO"
           "rigNumFrames\n";
    out << rate << '\t' << rate << '\t' << t.time.size() << '\t' << nm << '\t' << units << '\t'
        << rate << "\t1\t" << t.time.size() << "\n";
    out << "Frame#\tTime";
    for (const auto& m : mt.markers) out << '\t' << m << "\t\t";
    out << "\n\t";
    for (size_t i = 1; i <= nm; ++i) out << "\tX" << i << "\tY" << i << "\tZ" << i;
    out << "\n\n";
    out.precision(12);
    for (int r = 0; r < t.time.size(); ++r) {
        out << (mt.frameNumbers.size() == t.time.size() ? mt.frameNumbers[r] : r + 1) << '\t'
            << t.time[r];
        for (int c = 0; c < t.data.cols(); ++c) {
            out << '\t';
            if (std::isfinite(t.data(r, c))) out << scale * t.data(r, c);
        }
        out << '\n';
    }
    if (!out) fail("error while writing '", path, "'");
}

}  // namespace neuromech
