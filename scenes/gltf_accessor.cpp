#include "scenes/gltf_accessor.h"

#include "scenes/asset_error.h"
#include "sim/error.h"
#include "sim/memory_limit.h"

#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <cstring>
#include <limits>

namespace depthsim::scenes::gltf {
namespace {

static_assert(std::endian::native == std::endian::little,
              "glTF buffers are little-endian and are read with memcpy");

int component_size(int component_type) {
    switch (component_type) {
        case TINYGLTF_COMPONENT_TYPE_BYTE:
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
            return 1;
        case TINYGLTF_COMPONENT_TYPE_SHORT:
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
            return 2;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
        case TINYGLTF_COMPONENT_TYPE_FLOAT:
            return 4;
        default:
            return 0;  // INT and DOUBLE exist in tinygltf but not in glTF 2.0
    }
}

int component_count(int type) {
    switch (type) {
        case TINYGLTF_TYPE_SCALAR:
            return 1;
        case TINYGLTF_TYPE_VEC2:
            return 2;
        case TINYGLTF_TYPE_VEC3:
            return 3;
        case TINYGLTF_TYPE_VEC4:
            return 4;
        case TINYGLTF_TYPE_MAT4:
            return 16;  // column-major; no column padding for any component size
        default:
            return 0;  // MAT2 and MAT3 are never read here
    }
}

template <typename T>
T load(const unsigned char* bytes) {
    T value;
    std::memcpy(&value, bytes, sizeof value);
    return value;
}

// Integer to float conversion of normalized components as tabulated in the glTF 2.0
// specification (section "Animations", and KHR_mesh_quantization): signed values divide
// by 2^(n-1) - 1 and clamp at -1, unsigned values divide by 2^n - 1.
double decode(const unsigned char* bytes, int component_type, bool normalized) {
    switch (component_type) {
        case TINYGLTF_COMPONENT_TYPE_BYTE: {
            const double c = load<std::int8_t>(bytes);
            return normalized ? std::max(c / 127.0, -1.0) : c;
        }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: {
            const double c = load<std::uint8_t>(bytes);
            return normalized ? c / 255.0 : c;
        }
        case TINYGLTF_COMPONENT_TYPE_SHORT: {
            const double c = load<std::int16_t>(bytes);
            return normalized ? std::max(c / 32767.0, -1.0) : c;
        }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
            const double c = load<std::uint16_t>(bytes);
            return normalized ? c / 65535.0 : c;
        }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
            return load<std::uint32_t>(bytes);
        default:
            return load<float>(bytes);
    }
}

void decode_elements(const unsigned char* first, std::size_t stride, std::size_t count,
                     int components, int component_type, bool normalized, double* out) {
    const auto csize = static_cast<std::size_t>(component_size(component_type));
    for (std::size_t i = 0; i < count; ++i) {
        const unsigned char* element = first + i * stride;
        for (int c = 0; c < components; ++c) {
            *out++ =
                decode(element + static_cast<std::size_t>(c) * csize, component_type, normalized);
        }
    }
}

struct Strided {
    const unsigned char* first = nullptr;
    std::size_t stride = 0;
};

// Locates `count` elements of `element_size` bytes at `byte_offset` inside a bufferView,
// checking the view against its buffer and the elements against the view (glTF 2.0,
// "Data Alignment": offset + stride * (count - 1) + element size <= byteLength). `packed`
// ignores the view's byteStride (sparse index and value views are tightly packed).
Strided locate(const tinygltf::Model& model, int view_index, std::size_t byte_offset,
               std::size_t count, std::size_t element_size, bool packed, const std::string& what) {
    if (view_index < 0 || static_cast<std::size_t>(view_index) >= model.bufferViews.size()) {
        throw AssetError(fmt::format("{}: bufferView {} does not exist ({} bufferViews)", what,
                                     view_index, model.bufferViews.size()));
    }
    const tinygltf::BufferView& view = model.bufferViews[static_cast<std::size_t>(view_index)];
    if (view.buffer < 0 || static_cast<std::size_t>(view.buffer) >= model.buffers.size()) {
        throw AssetError(fmt::format("{}: bufferView {} refers to buffer {}, which does not exist",
                                     what, view_index, view.buffer));
    }
    const std::size_t buffer_size =
        model.buffers[static_cast<std::size_t>(view.buffer)].data.size();
    if (view.byteLength > buffer_size || view.byteOffset > buffer_size - view.byteLength) {
        throw AssetError(fmt::format(
            "{}: bufferView {} (byteOffset {}, byteLength {}) runs past the end of buffer {} "
            "({} bytes)",
            what, view_index, view.byteOffset, view.byteLength, view.buffer, buffer_size));
    }
    std::size_t stride = element_size;
    if (!packed && view.byteStride != 0) {
        if (view.byteStride < element_size) {
            throw AssetError(fmt::format(
                "{}: byteStride {} of bufferView {} is smaller than the element size {}", what,
                view.byteStride, view_index, element_size));
        }
        stride = view.byteStride;
    }
    if (count == 0) return {nullptr, stride};
    const std::size_t length = view.byteLength;
    if (byte_offset > length || element_size > length - byte_offset ||
        count - 1 > (length - byte_offset - element_size) / stride) {
        throw AssetError(fmt::format(
            "{}: {} elements of {} bytes (stride {}) from byteOffset {} run past the end of "
            "bufferView {} ({} bytes)",
            what, count, element_size, stride, byte_offset, view_index, length));
    }
    const unsigned char* data = model.buffers[static_cast<std::size_t>(view.buffer)].data.data();
    return {data + view.byteOffset + byte_offset, stride};
}

const tinygltf::Accessor& get_accessor(const tinygltf::Model& model, int index,
                                       const std::string& what) {
    if (index < 0 || static_cast<std::size_t>(index) >= model.accessors.size()) {
        throw AssetError(fmt::format("{}: accessor {} does not exist ({} accessors)", what, index,
                                     model.accessors.size()));
    }
    return model.accessors[static_cast<std::size_t>(index)];
}

void check_component_type(const tinygltf::Accessor& accessor, const std::string& where) {
    const int type = accessor.componentType;
    if (component_size(type) == 0) {
        throw AssetError(fmt::format("{}: componentType {} is not allowed in glTF 2.0", where,
                                     component_type_name(type)));
    }
    // accessor.schema.json: normalized must not be true for FLOAT or UNSIGNED_INT.
    if (accessor.normalized &&
        (type == TINYGLTF_COMPONENT_TYPE_FLOAT || type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)) {
        throw AssetError(fmt::format("{}: normalized is not allowed with componentType {}", where,
                                     component_type_name(type)));
    }
}

bool is_unsigned_index_type(int component_type) {
    return component_type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE ||
           component_type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT ||
           component_type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
}

// glTF 2.0, "Sparse Accessors": the values replace the elements at the sparse indices.
void apply_sparse(const tinygltf::Model& model, const tinygltf::Accessor& accessor,
                  const std::string& where, AccessorValues& out) {
    const auto& sparse = accessor.sparse;
    if (sparse.count < 1 || static_cast<std::size_t>(sparse.count) > accessor.count) {
        throw AssetError(fmt::format("{}: sparse.count {} must be in [1, {}]", where, sparse.count,
                                     accessor.count));
    }
    if (sparse.indices.byteOffset < 0 || sparse.values.byteOffset < 0) {
        throw AssetError(fmt::format("{}: sparse byteOffset must be >= 0", where));
    }
    const int index_type = sparse.indices.componentType;
    if (!is_unsigned_index_type(index_type)) {
        throw AssetError(fmt::format(
            "{}: sparse.indices componentType {} is not allowed (expected UNSIGNED_BYTE, "
            "UNSIGNED_SHORT or UNSIGNED_INT)",
            where, component_type_name(index_type)));
    }
    const auto n = static_cast<std::size_t>(sparse.count);
    const auto components = static_cast<std::size_t>(out.components);
    const Strided indices = locate(
        model, sparse.indices.bufferView, static_cast<std::size_t>(sparse.indices.byteOffset), n,
        static_cast<std::size_t>(component_size(index_type)), true, where + " sparse.indices");
    const Strided values =
        locate(model, sparse.values.bufferView, static_cast<std::size_t>(sparse.values.byteOffset),
               n, components * static_cast<std::size_t>(component_size(accessor.componentType)),
               true, where + " sparse.values");
    for (std::size_t k = 0; k < n; ++k) {
        const auto target =
            static_cast<std::size_t>(decode(indices.first + k * indices.stride, index_type, false));
        if (target >= accessor.count) {
            throw AssetError(
                fmt::format("{}: sparse index {} (entry {}) is out of range ({} elements)", where,
                            target, k, accessor.count));
        }
        decode_elements(values.first + k * values.stride, 0, 1, out.components,
                        accessor.componentType, accessor.normalized,
                        out.values.data() + target * components);
    }
}

std::string type_list(const std::vector<int>& types) {
    std::string list;
    for (std::size_t i = 0; i < types.size(); ++i) {
        if (i > 0) list += i + 1 == types.size() ? " or " : ", ";
        list += type_name(types[i]);
    }
    return list;
}

}  // namespace

AccessorValues read_accessor(const tinygltf::Model& model, int index,
                             const std::vector<int>& allowed_types, const std::string& what) {
    const tinygltf::Accessor& accessor = get_accessor(model, index, what);
    const std::string where = fmt::format("accessor {} ({})", index, what);
    if (std::find(allowed_types.begin(), allowed_types.end(), accessor.type) ==
        allowed_types.end()) {
        throw AssetError(fmt::format("{}: type {} is not allowed here (expected {})", where,
                                     type_name(accessor.type), type_list(allowed_types)));
    }
    DS_CHECK(component_count(accessor.type) > 0, "allowed type {}", accessor.type);
    check_component_type(accessor, where);
    // Vertex indices are 32-bit, so no usable accessor has more elements; the limit also
    // bounds the allocation for accessors without a bufferView (all zeros plus sparse).
    if (accessor.count > std::numeric_limits<std::uint32_t>::max()) {
        throw AssetError(fmt::format("{}: count {} exceeds 2^32 - 1", where, accessor.count));
    }
    AccessorValues out;
    out.type = accessor.type;
    out.components = component_count(accessor.type);
    out.count = accessor.count;
    const auto components = static_cast<std::size_t>(out.components);
    // The elements are checked against the buffer before anything is allocated, so a count
    // the file does not hold is refused, not allocated.
    Strided data;
    if (accessor.bufferView >= 0) {
        const std::size_t element_size =
            components * static_cast<std::size_t>(component_size(accessor.componentType));
        data = locate(model, accessor.bufferView, accessor.byteOffset, out.count, element_size,
                      false, where);
    } else {
        // No bufferView: zeros ("Accessors"), then the sparse values; the count is only
        // bounded by the memory limit.
        const std::uint64_t bytes = std::uint64_t{out.count} * components * sizeof(double);
        if (bytes > sim::memory_limit()) {
            throw AssetError(fmt::format(
                "{}: count {} without a bufferView needs {}, above the memory limit of {} "
                "(raise it with --memory-limit)",
                where, accessor.count, sim::format_bytes(bytes),
                sim::format_bytes(sim::memory_limit())));
        }
    }
    out.values.assign(out.count * components, 0.0);
    if (data.first != nullptr) {
        decode_elements(data.first, data.stride, out.count, out.components, accessor.componentType,
                        accessor.normalized, out.values.data());
    }
    if (accessor.sparse.isSparse) apply_sparse(model, accessor, where, out);
    return out;
}

std::vector<std::uint32_t> read_indices(const tinygltf::Model& model, int index,
                                        const std::string& what) {
    const tinygltf::Accessor& accessor = get_accessor(model, index, what);
    if (!is_unsigned_index_type(accessor.componentType) || accessor.normalized) {
        throw AssetError(
            fmt::format("accessor {} ({}): componentType {}{} is not allowed for indices (expected "
                        "UNSIGNED_BYTE, UNSIGNED_SHORT or UNSIGNED_INT)",
                        index, what, accessor.normalized ? "normalized " : "",
                        component_type_name(accessor.componentType)));
    }
    const AccessorValues values = read_accessor(model, index, {TINYGLTF_TYPE_SCALAR}, what);
    std::vector<std::uint32_t> indices(values.values.size());
    // Exact: every unsigned 32-bit integer is representable as a double.
    std::transform(values.values.begin(), values.values.end(), indices.begin(),
                   [](double v) { return static_cast<std::uint32_t>(v); });
    return indices;
}

std::string type_name(int type) {
    switch (type) {
        case TINYGLTF_TYPE_SCALAR:
            return "SCALAR";
        case TINYGLTF_TYPE_VEC2:
            return "VEC2";
        case TINYGLTF_TYPE_VEC3:
            return "VEC3";
        case TINYGLTF_TYPE_VEC4:
            return "VEC4";
        case TINYGLTF_TYPE_MAT2:
            return "MAT2";
        case TINYGLTF_TYPE_MAT3:
            return "MAT3";
        case TINYGLTF_TYPE_MAT4:
            return "MAT4";
        default:
            return fmt::format("type {}", type);
    }
}

std::string component_type_name(int component_type) {
    switch (component_type) {
        case TINYGLTF_COMPONENT_TYPE_BYTE:
            return "BYTE";
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
            return "UNSIGNED_BYTE";
        case TINYGLTF_COMPONENT_TYPE_SHORT:
            return "SHORT";
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
            return "UNSIGNED_SHORT";
        case TINYGLTF_COMPONENT_TYPE_INT:
            return "INT";
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
            return "UNSIGNED_INT";
        case TINYGLTF_COMPONENT_TYPE_FLOAT:
            return "FLOAT";
        case TINYGLTF_COMPONENT_TYPE_DOUBLE:
            return "DOUBLE";
        default:
            return std::to_string(component_type);
    }
}

}  // namespace depthsim::scenes::gltf
