// Per-frame log as CSV: a header line of column names, then one line per row, flushed at once
// so a killed run keeps every completed row. Numbers are written in their shortest exact form.
#pragma once
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

namespace pellet::io {

class CsvLog {
 public:
  // Starts a new log at `path` (replacing any old one) and writes the header.
  CsvLog(std::filesystem::path path, std::vector<std::string> columns);

  // Reopens an existing log after a restart from t_resume: keeps the header and the rows whose
  // first column (the time, s) is <= t_resume, drops later rows and any partial last line, then
  // appends. If the file is missing or empty it is started afresh. Throws std::runtime_error if
  // the existing header differs from `columns`.
  static CsvLog resume(std::filesystem::path path, std::vector<std::string> columns,
                       double t_resume);

  CsvLog(CsvLog&& o) noexcept;
  CsvLog& operator=(CsvLog&& o) noexcept;
  CsvLog(const CsvLog&) = delete;
  CsvLog& operator=(const CsvLog&) = delete;
  ~CsvLog();

  // Appends one line; values.size() must equal columns().size() (std::invalid_argument).
  void row(const std::vector<double>& values);

  const std::vector<std::string>& columns() const { return columns_; }
  const std::filesystem::path& path() const { return path_; }

 private:
  CsvLog() = default;
  void open(const char* mode);

  std::filesystem::path path_;
  std::vector<std::string> columns_;
  std::FILE* file_ = nullptr;
};

}  // namespace pellet::io
