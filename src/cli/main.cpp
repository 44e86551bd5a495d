// pelletizer: the command-line tool. Subcommands:
//   run SCENE.cfg [--section.key=value ...] [--resume] [--quiet]   simulate a scene
//   bridge --radius-a R --radius-b R|wall --volume V --gap S,...    probe the liquid-bridge model
//   accuracy [SCENE.cfg]                                             error against run time report
//   sweep SCENE.cfg --vary section.key=v1,v2,... [...]               one charge, several conditions
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>
#include <vector>

#include "cli/accuracy.hpp"
#include "cli/bridge_probe.hpp"
#include "cli/sweep.hpp"
#include "geometry/stl.hpp"
#include "scene/run.hpp"
#include "scene/scene_config.hpp"

namespace {

const char* kUsage =
    "usage: pelletizer <command> [options]\n"
    "\n"
    "commands:\n"
    "  run SCENE.cfg [--section.key=value ...] [--resume] [--quiet]\n"
    "        simulate a pan scene; writes VTU/PVD series, log.csv and checkpoints to output.dir\n"
    "  bridge [options]   print liquid-bridge force, geometry and rupture distance (CSV); --help "
    "for options\n"
    "  accuracy [SCENE.cfg] [--out DIR] [--section.key=value ...]\n"
    "        error against run time report (dt ladder, restitution, bridges, mesh); --help for "
    "options\n"
    "  sweep SCENE.cfg --vary section.key=v1,v2,... [--vary ...] [--out DIR] [--resume]\n"
    "        settle the charge once, run it under every combination of the values and compare "
    "the\n        runs; --help for options\n"
    "\n"
    "pelletizer run --help lists every scene key with its unit and default.\n";

int run_command(int argc, char** argv) {
  std::string scene_file;
  std::vector<std::string> overrides;
  pellet::RunOptions opt;
  for (int k = 2; k < argc; ++k) {
    const std::string a = argv[k];
    if (a == "--help" || a == "-h") {
      std::printf(
          "usage: pelletizer run SCENE.cfg [--section.key=value ...] [--resume] [--quiet]\n\n"
          "Scene keys (in the file as `key = value` under [section], or on the command line as\n"
          "--section.key=value, which overrides the file):\n%s",
          pellet::scene_help().c_str());
      return 0;
    }
    if (a == "--resume")
      opt.resume = true;
    else if (a == "--quiet")
      opt.quiet = true;
    else if (a.rfind("--", 0) == 0)
      overrides.push_back(a);
    else if (scene_file.empty())
      scene_file = a;
    else
      throw pellet::SceneError("unexpected argument '" + a + "' (one scene file only)");
  }
  if (scene_file.empty())
    throw pellet::SceneError("pelletizer run: no scene file given (see pelletizer run --help)");
  const pellet::Scene scene = pellet::load_scene(scene_file, overrides);
  if (!opt.quiet) std::fprintf(stderr, "effective scene:\n%s\n", scene.effective_text.c_str());
  return pellet::run_scene(scene, opt);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h") ||
      !std::strcmp(argv[1], "help")) {
    std::printf("%s", kUsage);
    if (argc >= 2) std::printf("\nScene keys:\n%s", pellet::scene_help().c_str());
    return argc < 2 ? 2 : 0;
  }
  const std::string cmd = argv[1];
  try {
    if (cmd == "run") return run_command(argc, argv);
    if (cmd == "bridge") return bridge_probe_main(argc - 1, argv + 1);
    if (cmd == "accuracy") return pellet::accuracy_main(argc - 1, argv + 1);
    if (cmd == "sweep") return pellet::sweep_main(argc - 1, argv + 1);
    std::fprintf(stderr, "pelletizer: unknown command '%s'\n\n%s", cmd.c_str(), kUsage);
    return 2;
  } catch (const pellet::SceneError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  } catch (const pellet::MeshError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}
