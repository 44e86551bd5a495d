// A ParaView time series (.pvd): a small XML index of (time, .vtu file) entries, rewritten
// atomically after every add, so a run killed at any moment leaves a series ParaView opens.
// File names are stored relative to the .pvd's directory, so an output folder can be moved.
#pragma once
#include <filesystem>
#include <string>
#include <vector>

namespace pellet::io {

class PvdSeries {
 public:
  struct Entry {
    double time;       // s
    std::string file;  // relative to dir()
  };

  // Starts a new, empty series <dir>/<name>.pvd (replacing any old one).
  PvdSeries(std::filesystem::path dir, std::string name);

  // Reopens <dir>/<name>.pvd after a restart from t_resume (s): keeps entries with
  // time <= t_resume (those frames exist and belong to the resumed history), drops later ones,
  // and rewrites the file. Throws std::runtime_error if the file is missing or malformed.
  static PvdSeries resume(std::filesystem::path dir, std::string name, double t_resume);

  // Appends a frame and rewrites the .pvd. A relative `vtu_file` is relative to dir() (usually
  // a plain file name); an absolute one is made relative to dir(). Times must increase strictly
  // (std::invalid_argument otherwise).
  void add(double time, const std::string& vtu_file);

  const std::vector<Entry>& entries() const { return entries_; }
  const std::filesystem::path& dir() const { return dir_; }
  std::filesystem::path path() const;  // <dir>/<name>.pvd

  // Entries of an existing .pvd, in file order, `file` as written (relative to the .pvd's
  // directory, or absolute). An empty collection gives no entries. Throws std::runtime_error
  // "cannot read '<path>': ..." when the file is missing, empty, not a collection, not valid
  // XML (truncated) or has a DataSet without a numeric timestep or a file.
  static std::vector<Entry> read(const std::filesystem::path& pvd_path);

 private:
  PvdSeries() = default;
  void rewrite() const;

  std::filesystem::path dir_;
  std::string name_;
  std::vector<Entry> entries_;
};

// Shortest text that reads back as exactly `v` ("%.17g" would also round-trip, but is longer).
std::string format_double(double v);

}  // namespace pellet::io
