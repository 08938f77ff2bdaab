#include "sim/exr_io.h"

#include "sim/atomic_file.h"
#include "sim/error.h"
#include "sim/exr_header_check.h"
#include "sim/params.h"

#include <OpenEXR/Iex.h>
#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfIO.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfStringAttribute.h>
#include <OpenEXR/ImfStringVectorAttribute.h>
#include <OpenEXR/ImfThreading.h>
#include <tbb/info.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <map>
#include <string>
#include <vector>

namespace depthsim::sim {

namespace fs = std::filesystem;

namespace {

constexpr const char* kMetadataAttribute = "depthsim/metadata";
constexpr const char* kChannelsAttribute = "depthsim/channels";
const std::string kUnitPrefix = "depthsim/unit/";
const std::string kDescriptionPrefix = "depthsim/description/";
// OpenEXR silently truncates channel and attribute names to 255 characters; longer names
// are refused so that depthsim/description/<channel> always fits.
const std::size_t kMaxChannelName = 255 - kDescriptionPrefix.size();

// The whole file is encoded in memory and then written with write_file_atomic, so that
// file-system errors carry errno's reason and OpenEXR never sees the temporary's name.
class MemoryOStream final : public Imf::OStream {
  public:
    explicit MemoryOStream(const std::string& name) : Imf::OStream(name.c_str()) {}
    void write(const char c[], int n) override {
        const std::size_t count = static_cast<std::size_t>(n);
        if (m_pos + count > m_bytes.size()) m_bytes.resize(m_pos + count);
        std::memcpy(m_bytes.data() + m_pos, c, count);
        m_pos += count;
    }
    std::uint64_t tellp() override { return m_pos; }
    void seekp(std::uint64_t pos) override { m_pos = static_cast<std::size_t>(pos); }
    const std::string& bytes() const { return m_bytes; }

  private:
    std::string m_bytes;
    std::size_t m_pos = 0;
};

class MemoryIStream final : public Imf::IStream {
  public:
    MemoryIStream(const std::string& bytes, const std::string& name)
        : Imf::IStream(name.c_str()), m_bytes(bytes) {}
    bool read(char c[], int n) override {
        const std::size_t count = static_cast<std::size_t>(n);
        if (m_pos > m_bytes.size() || count > m_bytes.size() - m_pos) {
            throw Iex::InputExc("unexpected end of file");
        }
        std::memcpy(c, m_bytes.data() + m_pos, count);
        m_pos += count;
        return m_pos < m_bytes.size();
    }
    std::uint64_t tellg() override { return m_pos; }
    void seekg(std::uint64_t pos) override { m_pos = static_cast<std::size_t>(pos); }

  private:
    const std::string& m_bytes;
    std::size_t m_pos = 0;
};

Imf::Header make_header(const Frame& frame) {
    Imf::Header header(frame.width(), frame.height());
    header.compression() = Imf::ZIP_COMPRESSION;
    header.lineOrder() = Imf::INCREASING_Y;
    Imf::StringVector names;
    for (const Channel& c : frame.channels()) {
        const Imf::PixelType type = c.type() == ChannelType::kFloat32 ? Imf::FLOAT : Imf::UINT;
        header.channels().insert(c.name, Imf::Channel(type));
        names.push_back(c.name);
        if (!c.unit.empty()) header.insert(kUnitPrefix + c.name, Imf::StringAttribute(c.unit));
        if (!c.description.empty()) {
            header.insert(kDescriptionPrefix + c.name, Imf::StringAttribute(c.description));
        }
    }
    header.insert(kChannelsAttribute, Imf::StringVectorAttribute(names));
    header.insert(kMetadataAttribute, Imf::StringAttribute(frame.metadata().dump()));
    return header;
}

// Imf::Slice takes char* for reading and writing alike; when writing it only reads.
template <typename T>
char* slice_base(const std::vector<T>& pixels) {
    return const_cast<char*>(reinterpret_cast<const char*>(pixels.data()));
}

Imf::FrameBuffer output_frame_buffer(const Frame& frame) {
    Imf::FrameBuffer buffer;
    const std::size_t width = static_cast<std::size_t>(frame.width());
    for (const Channel& c : frame.channels()) {
        if (c.type() == ChannelType::kFloat32) {
            const auto& pixels = std::get<std::vector<float>>(c.data);
            buffer.insert(c.name, Imf::Slice(Imf::FLOAT, slice_base(pixels), sizeof(float),
                                             sizeof(float) * width));
        } else {
            const auto& pixels = std::get<std::vector<std::uint32_t>>(c.data);
            buffer.insert(c.name, Imf::Slice(Imf::UINT, slice_base(pixels), sizeof(std::uint32_t),
                                             sizeof(std::uint32_t) * width));
        }
    }
    return buffer;
}

}  // namespace

void write_exr(const Frame& frame, const fs::path& path) {
    DS_CHECK(frame.width() > 0 && frame.height() > 0, "cannot write an empty {}x{} frame",
             frame.width(), frame.height());
    for (const Channel& c : frame.channels()) {
        if (c.name.size() > kMaxChannelName) {
            throw OutputError(path.string() + ": cannot write EXR: channel name '" +
                              c.name.substr(0, 32) + "...' has " + std::to_string(c.name.size()) +
                              " characters, at most " + std::to_string(kMaxChannelName) + " fit");
        }
    }
    MemoryOStream stream(path.string());
    try {
        // Line blocks compressed on as many threads as the run's arena has (OpenEXR's own
        // pool, sized once for the machine): OpenEXR writes them in order whatever the
        // thread count, so the bytes do not change (ExrIo.SameBytesOnOneAndTwoThreads).
        static const int pool_threads = [] {
            const int n = std::max(1, tbb::info::default_concurrency());
            Imf::setGlobalThreadCount(n);
            return n;
        }();
        const int threads = std::clamp(tbb::this_task_arena::max_concurrency(), 1, pool_threads);
        Imf::OutputFile file(stream, make_header(frame), threads);
        file.setFrameBuffer(output_frame_buffer(frame));
        file.writePixels(frame.height());
        // The destructor writes the scanline offset table, so it must run before the bytes
        // are taken.
    } catch (const std::exception& e) {
        throw OutputError(path.string() + ": cannot write EXR: " + e.what());
    }
    write_file_atomic(path, stream.bytes());
}

namespace {

[[noreturn]] void throw_read_error(const fs::path& path, const std::string& reason) {
    throw IoError(path.string() + ": cannot read EXR: " + reason);
}

std::string string_attribute(const Imf::Header& header, const std::string& name) {
    const auto* attribute = header.findTypedAttribute<Imf::StringAttribute>(name);
    return attribute ? attribute->value() : std::string();
}

// Allocates one Channel per EXR channel (alphabetical, as OpenEXR lists them) and points
// `buffer` at their pixels, which stay put when the Channels are moved.
std::vector<Channel> allocate_channels(const fs::path& path, const Imf::Header& header,
                                       std::size_t pixel_count, Imf::FrameBuffer& buffer) {
    const int width = header.dataWindow().size().x + 1;
    const Imf::ChannelList& list = header.channels();
    std::vector<Channel> channels;
    for (auto it = list.begin(); it != list.end(); ++it) {
        const std::string name = it.name();
        const Imf::Channel& info = it.channel();
        if (info.xSampling != 1 || info.ySampling != 1) {
            throw_read_error(path, "channel '" + name + "' is subsampled (" +
                                       std::to_string(info.xSampling) + "x" +
                                       std::to_string(info.ySampling) + "), not supported");
        }
        Channel c{name,
                  string_attribute(header, kUnitPrefix + name),
                  string_attribute(header, kDescriptionPrefix + name),
                  {}};
        char* base = nullptr;
        std::size_t stride = 0;
        Imf::PixelType type = Imf::FLOAT;
        if (info.type == Imf::UINT) {
            c.data = std::vector<std::uint32_t>(pixel_count, 0u);
            base = slice_base(std::get<std::vector<std::uint32_t>>(c.data));
            stride = sizeof(std::uint32_t);
            type = Imf::UINT;
        } else {
            // HALF is converted to float by OpenEXR when the slice is FLOAT.
            c.data = std::vector<float>(pixel_count, 0.0f);
            base = slice_base(std::get<std::vector<float>>(c.data));
            stride = sizeof(float);
        }
        channels.push_back(std::move(c));
        buffer.insert(name, Imf::Slice(type, base, stride, stride * width));
    }
    return channels;
}

// Frame order from the depthsim/channels attribute if it names exactly the file's channels,
// else OpenEXR's alphabetical order.
void restore_channel_order(const Imf::Header& header, std::vector<Channel>& channels) {
    const auto* attribute =
        header.findTypedAttribute<Imf::StringVectorAttribute>(kChannelsAttribute);
    if (attribute == nullptr) return;
    std::map<std::string, std::size_t> rank;
    for (const std::string& name : attribute->value()) rank.emplace(name, rank.size());
    if (rank.size() != channels.size()) return;
    for (const Channel& c : channels) {
        if (rank.count(c.name) == 0) return;
    }
    std::sort(channels.begin(), channels.end(), [&](const Channel& a, const Channel& b) {
        return rank.at(a.name) < rank.at(b.name);
    });
}

nlohmann::json read_metadata(const fs::path& path, const Imf::Header& header) {
    const auto* attribute = header.findTypedAttribute<Imf::StringAttribute>(kMetadataAttribute);
    if (attribute == nullptr) return nlohmann::json::object();
    try {
        check_json_depth(attribute->value(), path.string() + " (attribute depthsim/metadata)");
        return nlohmann::json::parse(attribute->value());
    } catch (const nlohmann::json::exception& e) {
        throw_read_error(path, std::string("attribute '") + kMetadataAttribute +
                                   "' is not valid JSON: " + e.what());
    }
}

Frame read_pixels(const fs::path& path, Imf::InputFile& file) {
    const Imf::Header& header = file.header();
    const Imath::Box2i window = header.dataWindow();
    if (window.min.x != 0 || window.min.y != 0) {
        throw_read_error(path, "data window starts at (" + std::to_string(window.min.x) + ", " +
                                   std::to_string(window.min.y) + "); only (0, 0) is supported");
    }
    const std::int64_t width = std::int64_t{window.max.x} + 1;
    const std::int64_t height = std::int64_t{window.max.y} + 1;
    std::int64_t channel_count = 0;
    for (auto it = header.channels().begin(); it != header.channels().end(); ++it) ++channel_count;
    check_exr_frame_size(path, width, height, channel_count);
    Frame frame(static_cast<int>(width), static_cast<int>(height));
    Imf::FrameBuffer buffer;
    std::vector<Channel> channels = allocate_channels(path, header, frame.pixel_count(), buffer);
    file.setFrameBuffer(buffer);
    file.readPixels(window.min.y, window.max.y);
    restore_channel_order(header, channels);
    for (Channel& c : channels) frame.add(std::move(c));
    frame.metadata() = read_metadata(path, header);
    return frame;
}

}  // namespace

Frame read_exr(const fs::path& path) {
    const std::string bytes = read_file_bytes(path, "EXR");
    check_exr_header(path, bytes);
    MemoryIStream stream(bytes, path.string());
    try {
        Imf::InputFile file(stream);
        return read_pixels(path, file);
    } catch (const Error&) {
        throw;
    } catch (const std::exception& e) {
        throw_read_error(path, e.what());
    }
}

}  // namespace depthsim::sim
