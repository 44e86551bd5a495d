// A scene: everything a run needs, typed and validated (SI units; angles in degrees only in
// the config file). Parsed from a config file of sections plus command-line overrides by
// scene_config.hpp; turned into a System by scene_build.hpp.
#pragma once
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace pellet {

struct PanSpec {
  std::string mesh;           // STL path ("" = generate from diameter/rim_height/segments)
  std::string mesh_resolved;  // the path actually read (after resolving relative paths)
  double mesh_scale = 1.0;    // multiply STL coordinates by this (0.001 for a file in mm)
  // The mesh's own rotation axis (x, y, z, -x, ... or a,b,c) and the point on it at the
  // container's bottom (auto, or x,y,z in the file's units): moved onto +z and the origin at load.
  std::string mesh_axis = "z", mesh_origin = "auto";
  double diameter = 0.28, rim_height = 0.07;  // generated pan (m)
  int segments = 128;
  double tilt_deg = 50;  // gradient angle: pan bottom to horizontal (deg)
  double rpm = 39;       // spin (rev/min)
  double kn = -1, restitution = -1, friction = -1;  // wall material; < 0 = the particles'
  double rolling_friction = -1;                     // wall mu_r; < 0 = contact.rolling_friction
  double contact_angle_deg = 0;                     // liquid contact angle on the pan surface (deg)
};

struct ParticleSpec {
  std::vector<double> diameters{0.016, 0.008, 0.004, 0.002, 0.001};  // m, one size class each
  std::vector<int64_t> counts{2, 43, 1466, 11868, 41823};
  double density = 2600;     // kg/m^3
  uint64_t seed = 1;         // random placement
  double fill_height = 0;    // body-frame height of the fill region (m); 0 = auto
  double settle_time = 0.3;  // s of settling in the resting pan before the timed run
  // m: every placed particle moved by a random offset in [-p, p] in each coordinate (0 = none);
  // two runs that differ only by it measure the chaos floor of a measure.
  double perturbation = 0;
  // Checkpoint (or run folder) whose particles replace the filling, placed as they lay in its
  // pan (scene/scene_build.cpp, place_bed); empty = fill. bed_resolved: the file actually read.
  std::string bed, bed_resolved;
};

struct ContactSpec {
  double kn = 1000;  // N/m
  double kt = -1;    // N/m; < 0 = 2/7 kn
  double restitution = 0.1;
  double friction = 0.484;
  bool clamp_attractive = true;
  // model: eta_n from model.md's formula (exact for the unclamped law; clamped, e = 0.1 gives
  // 0.253); exact_clamped: eta_n such that the clamped law gives exactly e (core/clamped_damping).
  std::string damping = "model";
  // Re-derive the normal damping for the discrete scheme at the run's dt, so that an isolated
  // head-on collision gives the law's restitution (core/discrete_restitution.hpp).
  bool discrete_damping = true;
  // Rolling resistance (core/rolling_resistance.hpp, EPSD): mu_r (0 = none, the paper's model)
  // and the rolling dashpot's fraction of critical damping eta_r.
  double rolling_friction = 0;
  double rolling_damping = 0.3;
};

struct LiquidSpec {
  double water_content = 0;              // kg water / kg solid
  double surface_tension = 0.0725;       // N/m
  double contact_angle_deg = 0;          // particle surfaces (deg)
  double bridge_fraction = 0.05;         // f_b in V_b = f_b (V_i + V_j)
  double liquid_density = 1000;          // kg/m^3
  std::string closure = "toroidal";      // toroidal | gorge | willett
  std::string rupture = "zero-suction";  // zero-suction | lian
  bool table = true;  // precomputed force table (fast path) instead of direct solve
  bool wet() const { return water_content > 0; }
};

struct RunSpec {
  double duration = 1.54;  // s of simulated time after settling
  double dt = 0;           // s; 0 = auto from the contact time
  // For dt = auto: t_c / steps_per_contact, within the packed-bed stability limits. 10: the
  // restitution of a head-on collision within 1 % of the law's (the damping derived for the
  // scheme), and with the dashpot cap well inside the packed-bed limits (t_c / 5.5 for the normal
  // modes at e = 0.1, t_c / 4.7 for the spins; uncapped they are t_c / 10.1 and t_c / 13.1);
  // README.md, "Time step".
  double steps_per_contact = 10;
  // The velocity the normal dashpot sees: half_step (v(t+dt/2), LAMMPS' and LIGGGHTS' scheme)
  // or predicted (v(t+dt/2) + dt/2 a(t)); core/stepper.hpp, core/timestep.hpp.
  std::string dashpot_velocity = "half_step";
  // Cap each contact's dashpots at its share of its particles' masses (System::dashpot_cap), so
  // the dashpots do not limit dt in a packed bed (core/timestep.hpp). Needs half_step.
  bool dashpot_cap = true;
  bool force_dt = false;  // accept a dt beyond the stability limit
  int threads = 0;        // 0 = all cores
  double skin = 0;        // neighbour skin (m); 0 = auto (auto_skin: max(r_min / 2, 50 m/s dt))
  // Particles faster than this quantile of the speeds get more skin at each list build
  // (System::skin_speed_quantile); 0 = none.
  double skin_speed_quantile = 0.99;
  double gravity = 9.81;  // m/s^2
  bool guards = true;     // stop on NaN, excessive overlap, energy blow-up, escaped particle
  double max_overlap =
      4;  // guard: overlap / smaller radius (4: the small sphere is engulfed twice over)
};

struct OutputSpec {
  std::string dir = "out";
  double fps = 30;                // frames per simulated second
  double checkpoint_every = 300;  // wall-clock seconds between checkpoints
  double first_checkpoint = 30;   // wall-clock seconds to the first one (if sooner than that)
  bool bridges = true;            // write the bridge series (only in wet scenes)
  bool progress = true;
};

struct Scene {
  std::string source;  // config file path ("" = defaults only)
  PanSpec pan;
  ParticleSpec particles;
  ContactSpec contact;
  LiquidSpec liquid;
  RunSpec run;
  OutputSpec output;
  std::string effective_text;  // the effective scene as config text (file + overrides + defaults)
  // Where each key given a value got it: the file's path or "command line" (errors name it).
  std::map<std::string, std::string> origin;
};

}  // namespace pellet
