#include "sim/frame.h"

#include "sim/error.h"

namespace depthsim::sim {

std::span<float> Frame::add_float(std::string name, std::string unit, std::string description,
                                  float fill) {
    add(Channel{std::move(name), std::move(unit), std::move(description),
                std::vector<float>(pixel_count(), fill)});
    return std::get<std::vector<float>>(m_channels.back().data);
}

std::span<std::uint32_t> Frame::add_uint(std::string name, std::string unit,
                                         std::string description) {
    add(Channel{std::move(name), std::move(unit), std::move(description),
                std::vector<std::uint32_t>(pixel_count(), 0u)});
    return std::get<std::vector<std::uint32_t>>(m_channels.back().data);
}

void Frame::add(Channel channel) {
    DS_CHECK(find(channel.name) == nullptr, "duplicate channel '{}'", channel.name);
    const std::size_t size = std::visit([](const auto& v) { return v.size(); }, channel.data);
    DS_CHECK(size == pixel_count(), "channel '{}' has {} pixels, frame has {}", channel.name, size,
             pixel_count());
    m_channels.push_back(std::move(channel));
}

const Channel* Frame::find(std::string_view name) const {
    for (const Channel& c : m_channels) {
        if (c.name == name) return &c;
    }
    return nullptr;
}

Channel* Frame::find(std::string_view name) {
    for (Channel& c : m_channels) {
        if (c.name == name) return &c;
    }
    return nullptr;
}

std::span<const float> Frame::floats(std::string_view name) const& {
    const Channel* c = find(name);
    DS_CHECK(c != nullptr && c->type() == ChannelType::kFloat32, "no float channel '{}'", name);
    return std::get<std::vector<float>>(c->data);
}

std::span<float> Frame::floats(std::string_view name) & {
    Channel* c = find(name);
    DS_CHECK(c != nullptr && c->type() == ChannelType::kFloat32, "no float channel '{}'", name);
    return std::get<std::vector<float>>(c->data);
}

std::span<const std::uint32_t> Frame::uints(std::string_view name) const& {
    const Channel* c = find(name);
    DS_CHECK(c != nullptr && c->type() == ChannelType::kUint32, "no uint channel '{}'", name);
    return std::get<std::vector<std::uint32_t>>(c->data);
}

}  // namespace depthsim::sim
