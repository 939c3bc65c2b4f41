#pragma once

// The CSV reader lives with the CSV writer in eval (otsv/eval/csv_reader.h); the report
// generator uses it under these names.

#include "otsv/eval/csv_reader.h"

namespace otsv::reports {

using eval::CsvData;
using eval::ParseCsv;
using eval::ReadCsvFile;

}  // namespace otsv::reports
