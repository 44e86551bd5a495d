// A run's log.csv read back (viz/run_log.hpp): values, an unfinished last line, errors that name
// the file, line and column; and the energy and contact plots of `pelletizer-viz analyze`.
#include <gtest/gtest.h>

#include <fstream>

#include "synthetic.hpp"
#include "viz/plot.hpp"
#include "viz/run_log.hpp"

using namespace pellet::viz;
using namespace pellet::viz::test;
namespace fs = std::filesystem;

namespace {
void write_file(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}
std::string error_of(const std::string& path) {
  try {
    read_run_log(path);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(RunLog, ReadsColumnsAndLeavesOutAnUnfinishedLastLine) {
  const std::string dir = scratch_dir("run_log");
  write_file(dir + "/log.csv",
             "time,kinetic,contacts\n0,0,0\n0.5,1.5e-3,12\r\n1,2.5e-07,40\n1.5,0.00");
  const RunLog log = read_run_log(dir + "/log.csv");
  ASSERT_EQ(log.columns, (std::vector<std::string>{"time", "kinetic", "contacts"}));
  ASSERT_EQ(log.rows.size(), 3u);  // the killed run's "1.5,0.00" is left out
  EXPECT_EQ(log.column("time"), (std::vector<double>{0, 0.5, 1}));
  EXPECT_EQ(log.column("kinetic"), (std::vector<double>{0, 1.5e-3, 2.5e-7}));
  EXPECT_EQ(log.column("contacts"), (std::vector<double>{0, 12, 40}));
  EXPECT_TRUE(log.column("bridges").empty());
}

TEST(RunLog, BrokenLogsNameTheFileLineAndColumn) {
  const std::string dir = scratch_dir("run_log_bad");
  write_file(dir + "/a.csv", "time,kinetic\n0,0\n0.1,abc\n");
  EXPECT_EQ(error_of(dir + "/a.csv"),
            dir + "/a.csv: line 3: column 'kinetic' is not a number: 'abc'");
  write_file(dir + "/b.csv", "time,kinetic\n0,0,7\n");
  EXPECT_EQ(error_of(dir + "/b.csv"), dir + "/b.csv: line 2: 3 fields, the header names 2");
  write_file(dir + "/c.csv", "");
  EXPECT_EQ(error_of(dir + "/c.csv"), dir + "/c.csv: empty (no header line)");
  EXPECT_EQ(error_of(dir + "/none.csv"), "cannot read " + dir + "/none.csv");
}

TEST(RunLog, AnalyzePlotsTheEnergyAndContacts) {
  const std::string dir = scratch_dir("run_log_plot");
  fs::create_directories(dir + "/run");
  // No log: a note says the plots are left out.
  std::vector<std::string> notes = write_log_plots(dir + "/run", dir + "/out", "run", 0.2);
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_NE(notes[0].find("log.csv"), std::string::npos) << notes[0];
  write_file(dir + "/run/log.csv",
             "time,kinetic,rotational,potential,elastic,contacts,bridges,wall_contacts\n"
             "0,0,0,0.01,0,0,0,0\n0.1,1e-2,1e-3,0.009,1e-5,10,12,4\n0.3,1e-4,1e-5,0.008,1e-6,"
             "20,25,9\n");
  fs::create_directories(dir + "/out");
  notes = write_log_plots(dir + "/run", dir + "/out", "run", 0.2);
  if (!gnuplot_available()) GTEST_SKIP() << "gnuplot is not installed";
  EXPECT_TRUE(notes.empty()) << notes[0];
  EXPECT_TRUE(fs::exists(dir + "/out/log_energy.png"));
  EXPECT_TRUE(fs::exists(dir + "/out/log_contacts.png"));
  // A broken log is a note, not a failed analysis.
  write_file(dir + "/run/log.csv", "time,kinetic\n0,x\n");
  notes = write_log_plots(dir + "/run", dir + "/out", "run", 0.2);
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_NE(notes[0].find("line 2: column 'kinetic'"), std::string::npos) << notes[0];
}
