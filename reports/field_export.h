// The displacement and strain fields for other tools (docs/tracking.md, layouts in
// docs/record-format.md): every frame's field as CSV rows, as VTK XML point clouds with a
// ParaView time collection (.pvd), and as one HDF5 file (a group per frame, one dataset per
// column, readable by h5py and MATLAB's h5read). Values that were not measured (a lost point, a
// strain window too empty) are empty cells in the CSV and NaN in VTK and HDF5.
#pragma once

#include <filesystem>

#include "core/database/database.h"
#include "core/record/test_record.h"

namespace tubescope {

// Each writes atomically and returns the number of frames written; Error naming the record
// when no frame has a field (run `tubescope process`), or naming the file that cannot be read
// or written.
int WriteStrainCsv(const TestRecord& record, Database& db, const std::filesystem::path& file);
// `dir`/fields_NNNNNN.vtp (followed points at their present place in the specimen frame of the
// reference, every column as point data) and `dir`/fields.pvd (their timestamps).
int WriteFieldsVtp(const TestRecord& record, Database& db, const std::filesystem::path& dir);
int WriteFieldsH5(const TestRecord& record, Database& db, const std::filesystem::path& file);

}  // namespace tubescope
