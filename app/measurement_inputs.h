// The measurement report's inputs read from a record's store: the run that made its fields.
#pragma once

#include <optional>
#include <string>

#include "core/database/database.h"
#include "core/record/test_record.h"
#include "reports/measurement_report.h"

namespace tubescope::app {

// The options and software version of the run that made the last field, and the stationary
// frames `stationary` ("A:B", or "" for none). Throws Error naming the record without a field.
MeasurementReportInputs MeasurementInputs(const TestRecord& record, Database& db,
                                          const std::string& stationary);
// The same where the record has a field and a calibration (none otherwise).
std::optional<MeasurementReportInputs> MeasurementInputsIfAny(const TestRecord& record,
                                                              Database& db,
                                                              const std::string& stationary);

}  // namespace tubescope::app
