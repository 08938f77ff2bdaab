#pragma once
// A one-line progress display on stderr, shown only when stderr is a terminal.

#include <cstdint>
#include <string>

namespace depthsim::tools {

class Progress {
  public:
    /// `total` units of work, described by `label` ("render").
    Progress(std::string label, std::int64_t total);
    ~Progress();
    /// Sets the total when it is known only once the work has begun.
    void set_total(std::int64_t total) { m_total = total; }
    /// Marks `done` units finished; `detail` names the current item.
    void update(std::int64_t done, const std::string& detail);
    /// Prints `line` on stderr above the progress line, which is drawn again after it.
    void print_above(const std::string& line);
    /// Ends the line (no-op when not shown).
    void finish();

  private:
    std::string m_label;
    std::int64_t m_total;
    bool m_enabled;
    bool m_finished = false;
    std::int64_t m_done = 0;
    std::string m_detail;
    bool m_drawn = false;
};

}  // namespace depthsim::tools
