#include "sim/frame_io.h"

#include "sim/atomic_file.h"
#include "sim/error.h"
#include "sim/exr_io.h"
#include "sim/png_io.h"
#include "sim/preview.h"

#include <fmt/format.h>

#include <memory>
#include <string>
#include <vector>

namespace depthsim::sim {

namespace fs = std::filesystem;

std::string frame_stem(std::int64_t frame_index) { return fmt::format("{:06d}", frame_index); }

nlohmann::json channel_list_json(const Frame& frame) {
    nlohmann::json list = nlohmann::json::array();
    for (const Channel& c : frame.channels()) {
        list.push_back({{"name", c.name},
                        {"type", c.type() == ChannelType::kFloat32 ? "float32" : "uint32"},
                        {"unit", c.unit},
                        {"description", c.description}});
    }
    return list;
}

namespace {

// The files of one frame, written onto their temporaries and renamed into place together
// (commit_all: all or none); errors name the file the user sees, not its temporary.
class FrameFiles {
  public:
    // Writes file `path` by calling write(temporary path).
    template <typename F>
    void add(const fs::path& path, const F& write) {
        m_files.push_back(std::make_unique<AtomicFile>(path));
        AtomicFile& file = *m_files.back();
        try {
            write(file.temp_path());
        } catch (const OutputError& e) {
            throw OutputError(final_name(e.what(), file));
        } catch (const IoError& e) {
            throw IoError(final_name(e.what(), file));
        }
    }

    std::vector<fs::path> commit() {
        commit_all(m_files);
        std::vector<fs::path> written;
        for (const auto& f : m_files) written.push_back(f->path());
        return written;
    }

  private:
    static std::string final_name(std::string message, const AtomicFile& file) {
        const std::string temp = file.temp_path().string();
        for (std::size_t at = message.find(temp); at != std::string::npos;
             at = message.find(temp, at)) {
            message.replace(at, temp.size(), file.path().string());
        }
        return message;
    }

    std::vector<std::unique_ptr<AtomicFile>> m_files;
};

}  // namespace

std::vector<fs::path> write_frame_files(Frame& frame, const fs::path& dir, std::int64_t frame_index,
                                        const std::string& suffix) {
    const std::string stem = frame_stem(frame_index) + suffix;
    FrameFiles files;

    frame.metadata()["channels"] = channel_list_json(frame);

    files.add(dir / (stem + ".exr"), [&](const fs::path& p) { write_exr(frame, p); });
    files.add(dir / (stem + ".json"),
              [&](const fs::path& p) { write_file_atomic(p, frame.metadata().dump(2) + "\n"); });

    if (frame.find("R") && frame.find("G") && frame.find("B")) {
        files.add(dir / (stem + "_preview.png"), [&](const fs::path& p) {
            write_png(p, frame.width(), frame.height(), 3,
                      image_preview(frame.floats("R"), frame.floats("G"), frame.floats("B"),
                                    frame.width(), frame.height()));
        });
    }
    const std::string raw_name = frame.metadata().value("preview_raw_channel", std::string("raw"));
    if (frame.find(raw_name) && frame.find(raw_name)->type() == ChannelType::kUint32) {
        const nlohmann::json& max = frame.metadata().value("adc_max_dn", nlohmann::json());
        files.add(dir / (stem + "_raw_preview.png"), [&](const fs::path& p) {
            write_png(p, frame.width(), frame.height(), 3,
                      raw_preview(frame.uints(raw_name), frame.width(), frame.height(),
                                  max.is_number() ? max.get<double>() : 4095.0));
        });
    }
    if (frame.find("Z")) {
        files.add(dir / (stem + "_depth_preview.png"), [&](const fs::path& p) {
            write_png(p, frame.width(), frame.height(), 3,
                      depth_preview(frame.floats("Z"), frame.width(), frame.height()));
        });
    }
    return files.commit();
}

}  // namespace depthsim::sim
