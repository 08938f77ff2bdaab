#include "tools/progress.h"

#include <unistd.h>

#include <cstdio>

namespace depthsim::tools {

Progress::Progress(std::string label, std::int64_t total)
    : m_label(std::move(label)), m_total(total), m_enabled(::isatty(STDERR_FILENO) == 1) {}

Progress::~Progress() { finish(); }

void Progress::update(std::int64_t done, const std::string& detail) {
    m_done = done;
    m_detail = detail;
    if (!m_enabled || m_total <= 0) return;
    m_drawn = true;
    const int percent = static_cast<int>(100 * done / m_total);
    std::fprintf(stderr, "\r\033[K%s: %lld/%lld (%d%%) %s", m_label.c_str(),
                 static_cast<long long>(done), static_cast<long long>(m_total), percent,
                 detail.c_str());
    std::fflush(stderr);
}

void Progress::print_above(const std::string& line) {
    const bool redraw = m_drawn && !m_finished;  // drawn only when enabled
    if (redraw) std::fprintf(stderr, "\r\033[K");
    std::fprintf(stderr, "%s\n", line.c_str());
    if (redraw) update(m_done, m_detail);
}

void Progress::finish() {
    if (!m_enabled || m_finished) return;
    m_finished = true;
    std::fprintf(stderr, "\n");
}

}  // namespace depthsim::tools
