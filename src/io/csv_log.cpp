#include "io/csv_log.hpp"

#include <cerrno>
#include <charconv>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "io/atomic_file.hpp"
#include "io/pvd_series.hpp"

namespace pellet::io {

namespace fs = std::filesystem;

namespace {

std::string header_line(const std::vector<std::string>& columns) {
  std::string s;
  for (std::size_t i = 0; i < columns.size(); ++i) {
    if (columns[i].find_first_of(",\n\"") != std::string::npos)
      throw std::invalid_argument("CSV column name '" + columns[i] +
                                  "' contains , or \" or newline");
    s += (i ? "," : "") + columns[i];
  }
  return s + "\n";
}

}  // namespace

CsvLog::CsvLog(fs::path path, std::vector<std::string> columns)
    : path_(std::move(path)), columns_(std::move(columns)) {
  const std::string header = header_line(columns_);
  write_text_atomically(path_, header);
  open("ab");
}

CsvLog CsvLog::resume(fs::path path, std::vector<std::string> columns, double t_resume) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  if (in) ss << in.rdbuf();
  const std::string text = ss.str();
  if (text.empty()) return CsvLog(std::move(path), std::move(columns));

  const std::string header = header_line(columns);
  if (text.compare(0, header.size(), header) != 0)
    throw std::runtime_error("cannot resume '" + path.string() +
                             "': its header differs from the columns " +
                             header.substr(0, header.size() - 1));
  std::string kept = header;
  for (std::size_t pos = header.size(); pos < text.size();) {
    const std::size_t eol = text.find('\n', pos);
    if (eol == std::string::npos) break;  // partial last line of a killed run
    double t = 0;
    const auto r = std::from_chars(text.data() + pos, text.data() + eol, t);
    if (r.ec == std::errc() && t <= t_resume) kept.append(text, pos, eol + 1 - pos);
    pos = eol + 1;
  }
  write_text_atomically(path, kept);
  CsvLog log;
  log.path_ = std::move(path);
  log.columns_ = std::move(columns);
  log.open("ab");
  return log;
}

CsvLog::CsvLog(CsvLog&& o) noexcept
    : path_(std::move(o.path_)), columns_(std::move(o.columns_)), file_(o.file_) {
  o.file_ = nullptr;
}

CsvLog& CsvLog::operator=(CsvLog&& o) noexcept {
  if (this != &o) {
    if (file_) std::fclose(file_);
    path_ = std::move(o.path_);
    columns_ = std::move(o.columns_);
    file_ = o.file_;
    o.file_ = nullptr;
  }
  return *this;
}

CsvLog::~CsvLog() {
  if (file_) std::fclose(file_);
}

void CsvLog::open(const char* mode) {
  file_ = std::fopen(path_.c_str(), mode);
  if (!file_)
    throw std::runtime_error("cannot open '" + path_.string() + "': " + std::strerror(errno));
}

void CsvLog::row(const std::vector<double>& values) {
  if (values.size() != columns_.size())
    throw std::invalid_argument("CSV row for '" + path_.string() + "' has " +
                                std::to_string(values.size()) + " values, expected " +
                                std::to_string(columns_.size()));
  if (!file_) throw std::logic_error("CsvLog::row on a moved-from log");
  std::string line;
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i) line += ',';
    line += format_double(values[i]);
  }
  line += '\n';
  if (std::fwrite(line.data(), 1, line.size(), file_) != line.size() || std::fflush(file_) != 0)
    throw std::runtime_error("cannot write '" + path_.string() + "': " + std::strerror(errno));
}

}  // namespace pellet::io
