#include "io/atomic_file.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace pellet::io {

namespace fs = std::filesystem;

fs::path temp_path_for(const fs::path& target) {
  return target.parent_path() / ("." + target.filename().string() + ".tmp");
}

size_t remove_stale_temporaries(const fs::path& dir) {
  std::error_code ec;
  size_t removed = 0;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    const bool temporary = name.size() > 5 && name[0] == '.' &&
                           name.compare(name.size() - 4, 4, ".tmp") == 0 && it->is_regular_file(ec);
    std::error_code ignored;
    if (temporary && fs::remove(it->path(), ignored)) ++removed;
  }
  return removed;
}

void write_atomically(const fs::path& target, const std::function<void(const fs::path&)>& write) {
  const fs::path dir = target.parent_path().empty() ? fs::path(".") : target.parent_path();
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    throw std::runtime_error("cannot write '" + target.string() + "': directory '" + dir.string() +
                             "' does not exist");
  }
  const fs::path tmp = temp_path_for(target);
  try {
    write(tmp);
  } catch (const std::exception& e) {
    fs::remove(tmp, ec);
    const std::string what = e.what();
    // Writers already name the target; avoid saying it twice.
    if (what.find(target.string()) != std::string::npos) throw std::runtime_error(what);
    throw std::runtime_error("cannot write '" + target.string() + "': " + what);
  }
  fs::rename(tmp, target, ec);
  if (ec) {
    std::error_code ignored;
    fs::remove(tmp, ignored);
    throw std::runtime_error("cannot write '" + target.string() +
                             "': rename failed: " + ec.message());
  }
}

void write_text_atomically(const fs::path& target, const std::string& text) {
  write_atomically(target, [&](const fs::path& tmp) {
    std::FILE* f = std::fopen(tmp.c_str(), "wb");
    if (!f) throw std::runtime_error(std::strerror(errno));
    const bool ok = std::fwrite(text.data(), 1, text.size(), f) == text.size();
    const int saved = errno;
    if (std::fclose(f) != 0 || !ok) throw std::runtime_error(std::strerror(ok ? errno : saved));
  });
}

}  // namespace pellet::io
