#pragma once
// Checks on an EXR file's bytes made before OpenEXR reads them. OpenEXR 3.1's C++ reader
// sizes some allocations by what the header claims before it can know whether the file
// holds that much (an attribute's string, the line offset table, the line and tile
// buffers), so a small corrupt file could make it allocate gigabytes. These checks walk the
// headers as that reader does and refuse such claims first, with the reason.

#include <cstdint>
#include <filesystem>
#include <string>

namespace depthsim::sim {

/// Walks the header(s) of an EXR file held in `bytes` as OpenEXR 3.1 reads them and throws
/// IoError("PATH: cannot read EXR: ...") when one of them claims more than the file can
/// hold or more than depthsim reads: an attribute value longer than the bytes that follow,
/// a data window above 2^28 pixels or 2^30 samples, a decoded frame above the memory limit
/// (sim::memory_limit()), a tile above 2^26 samples, or a line or tile offset table longer
/// than the rest of the file. Anything else malformed is left to OpenEXR, which refuses it.
void check_exr_header(const std::filesystem::path& path, const std::string& bytes);

/// The data window limits alone (also checked on the header OpenEXR parsed): throws the
/// same IoError for a window of `width` x `height` pixels and `channels` channels that
/// depthsim does not read.
void check_exr_frame_size(const std::filesystem::path& path, std::int64_t width,
                          std::int64_t height, std::int64_t channels);

}  // namespace depthsim::sim
