#pragma once
// A reader for NumPy's .npy format (version 1.0, 2.0 and 3.0): the magic "\x93NUMPY",
// a header dict {'descr': ..., 'fortran_order': ..., 'shape': (...)} and the raw array.
// Accepted: numeric dtypes float16/32/64, (u)int8/16/32/64 and bool, either byte order,
// C or Fortran order, shape (H, W) or (H, W, 1). Refused with the reason: object, string,
// complex, date and structured dtypes, other shapes.

#include <filesystem>
#include <vector>

namespace depthsim::estimators::scoring {

/// A 2-D array read from a .npy file, row-major (C order), top row first.
struct NpyArray {
    int width = 0;
    int height = 0;
    std::vector<float> values;  // float64 and integers beyond 2^24 are rounded to float32
    bool integer = false;       // stored as an integer or bool dtype
};

/// Reads `path`; throws sim::IoError "PATH: cannot read NPY: REASON" for an unreadable or
/// malformed file and sim::ConfigError "PATH: 'FIELD': expected ..., got ..." for a header
/// field outside what is supported (descr, fortran_order, shape).
NpyArray read_npy(const std::filesystem::path& path);

}  // namespace depthsim::estimators::scoring
