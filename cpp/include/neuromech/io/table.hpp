#pragma once
/// @file table.hpp
/// A time series read from or written to OpenSim storage files: one time column, named data
/// columns, header metadata. Values are stored as in the file; `inDegrees` says how to read angles.
#include <Eigen/Core>
#include <map>
#include <string>
#include <vector>

namespace neuromech {

/// A table of samples: time [s] (strictly increasing) and columns of data, row-major by sample.
struct TimeSeriesTable {
    std::string name;                 ///< first header line of a .mot/.sto ("Coordinates", ...)
    std::vector<std::string> labels;  ///< column labels, without "time"
    Eigen::VectorXd time;             ///< [nRows] seconds
    Eigen::MatrixXd data;             ///< [nRows x labels.size()]
    /// Whether rotational values are in degrees: 1 yes, 0 no, -1 the file does not say.
    int inDegrees = -1;
    std::map<std::string, std::string> metadata;  ///< every key=value line of the header
    std::vector<std::string> warnings;            ///< non-fatal findings while reading
    std::string sourceFile;

    /// Column index of `label`; throws std::out_of_range naming the file and the labels.
    int column(const std::string& label) const;
    int numRows() const { return static_cast<int>(time.size()); }
    int numColumns() const { return static_cast<int>(labels.size()); }
};

}  // namespace neuromech
