#include "neuromech/io/table.hpp"

#include "neuromech/core/error.hpp"

namespace neuromech {

int TimeSeriesTable::column(const std::string& label) const {
    for (size_t i = 0; i < labels.size(); ++i)
        if (labels[i] == label) return static_cast<int>(i);
    std::string list;
    for (size_t i = 0; i < labels.size() && i < 30; ++i) list += (i ? ", " : "") + labels[i];
    failIndex(sourceFile.empty() ? "table" : sourceFile, ": no column '", label,
              "'; columns: ", list, labels.size() > 30 ? ", ..." : "");
}

}  // namespace neuromech
