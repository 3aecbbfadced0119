#pragma once
// Progress on standard error: on a terminal one line rewritten in place, otherwise (a log, a
// pipe) one plain line per message. Lines that must stay (errors) are printed apart from it.

#include <unistd.h>

#include <iostream>
#include <memory>
#include <string>

#include "registration/registration.hpp"

namespace mocapreg {

class ProgressLine {
 public:
  explicit ProgressLine(std::string prefix = "mocapreg: ") : prefix_(std::move(prefix)) {}
  ProgressLine(const ProgressLine&) = delete;
  ProgressLine& operator=(const ProgressLine&) = delete;
  ~ProgressLine() {
    if (shown_) std::cerr << "\n";
  }
  void update(const std::string& text) {
    if (!tty_) {
      std::cerr << prefix_ << text << "\n";
      return;
    }
    std::cerr << "\r\033[K" << prefix_ << text << std::flush;
    shown_ = true;
  }
  void print(const std::string& text) {  // a line that stays
    std::cerr << (shown_ ? "\r\033[K" : "") << prefix_ << text << "\n";
    shown_ = false;
  }

 private:
  std::string prefix_;
  bool tty_ = isatty(STDERR_FILENO) != 0, shown_ = false;
};

// A Progress that updates one shared line; it ends when the last copy goes.
inline registration::Progress progress_line(const std::string& prefix = "mocapreg: ") {
  auto line = std::make_shared<ProgressLine>(prefix);
  return [line](const std::string& text) { line->update(text); };
}

}  // namespace mocapreg
