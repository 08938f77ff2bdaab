#pragma once
// A reader for NumPy's .npy format (version 1.0, 2.0 and 3.0): the magic "\x93NUMPY",
// a header dict {'descr': ..., 'fortran_order': ..., 'shape': (...)} and the raw array.
// Only what depth maps need is accepted: little-endian float32/float64 or uint8/uint16,
// C order, shape (H, W) or (H, W, 1).

#include <filesystem>
#include <vector>

namespace depthsim::estimators::scoring {

/// A 2-D array read from a .npy file, row-major (C order), top row first.
struct NpyArray {
    int width = 0;
    int height = 0;
    std::vector<float> values;  // float64 is rounded to float32
    bool integer = false;       // stored as uint8 or uint16
};

/// Reads `path`; throws sim::IoError "PATH: cannot read NPY: REASON" for an unreadable or
/// malformed file and sim::ConfigError "PATH: 'FIELD': expected ..., got ..." for a header
/// field outside what is supported (descr, fortran_order, shape).
NpyArray read_npy(const std::filesystem::path& path);

}  // namespace depthsim::estimators::scoring
