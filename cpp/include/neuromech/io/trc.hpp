#pragma once
/// @file trc.hpp
/// Motion-capture marker files (.trc, PathFileType 4): marker trajectories in mm or m.
#include <string>

#include "neuromech/io/table.hpp"

namespace neuromech {

/// Marker trajectories. `table.labels` are "<marker>_x", "_y", "_z"; values are in meters
/// (converted from the file's units); missing samples (blank fields) are NaN.
struct MarkerTable {
    TimeSeriesTable table;
    std::vector<std::string> markers;  ///< marker names in file order
    double dataRate = 0.0;             ///< [Hz]
    std::string fileUnits;             ///< units in the file ("mm" or "m")
    Eigen::VectorXi frameNumbers;      ///< Frame# column
};

/// Reads a .trc file; errors name the file and line.
MarkerTable readTrc(const std::string& path);
MarkerTable readTrcString(const std::string& text, const std::string& sourceName);
/// Writes a .trc with positions in `units` ("mm" or "m"); values in `markers` are meters.
void writeTrc(const MarkerTable& markers, const std::string& path, const std::string& units = "mm");

}  // namespace neuromech
