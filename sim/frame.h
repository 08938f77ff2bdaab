#pragma once
// One frame of sensor output: named image channels (raw measurements and ground
// truth) of one size, plus the metadata written to the JSON sidecar.

#include <nlohmann/json.hpp>

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace depthsim::sim {

enum class ChannelType { kFloat32, kUint32 };

/// A named image plane, row-major, top row first, pixel (x, y) at index y*width+x.
struct Channel {
    std::string name;         // e.g. "Z", "P.X", "instance"
    std::string unit;         // e.g. "m", "px", "" for ids
    std::string description;  // one line for the sidecar and `depthsim info`
    std::variant<std::vector<float>, std::vector<std::uint32_t>> data;

    ChannelType type() const {
        return std::holds_alternative<std::vector<float>>(data) ? ChannelType::kFloat32
                                                                : ChannelType::kUint32;
    }
};

class Frame {
  public:
    Frame() = default;
    Frame(int width, int height) : m_width(width), m_height(height) {}

    int width() const { return m_width; }
    int height() const { return m_height; }
    std::size_t pixel_count() const { return static_cast<std::size_t>(m_width) * m_height; }

    /// Adds a float channel filled with `fill`; returns its pixels.
    std::span<float> add_float(std::string name, std::string unit, std::string description,
                               float fill = 0.0f);
    /// Adds an unsigned integer channel filled with zero; returns its pixels.
    std::span<std::uint32_t> add_uint(std::string name, std::string unit, std::string description);
    /// Adds a ready channel (its size must match the frame).
    void add(Channel channel);

    const std::vector<Channel>& channels() const { return m_channels; }
    /// The channel called `name`, or nullptr.
    const Channel* find(std::string_view name) const;
    Channel* find(std::string_view name);
    /// Float pixels of channel `name`; throws InternalError if absent or not float.
    std::span<const float> floats(std::string_view name) const&;
    std::span<float> floats(std::string_view name) &;
    std::span<const std::uint32_t> uints(std::string_view name) const&;
    // A span into a temporary frame would dangle: refuse it at compile time.
    std::span<const float> floats(std::string_view name) const&& = delete;
    std::span<const std::uint32_t> uints(std::string_view name) const&& = delete;

    /// Sidecar metadata (written as OUT/<sensor>/<frame>.json).
    nlohmann::json& metadata() { return m_metadata; }
    const nlohmann::json& metadata() const { return m_metadata; }

  private:
    int m_width = 0;
    int m_height = 0;
    std::vector<Channel> m_channels;
    nlohmann::json m_metadata = nlohmann::json::object();
};

}  // namespace depthsim::sim
