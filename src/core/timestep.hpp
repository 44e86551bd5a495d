// Time-step analysis (model.md section 5): contact durations of every pair of particle types
// and of particle-wall contacts, the integrator's stability limit, and dt = auto.
#pragma once
#include <string>
#include <vector>

#include "core/clamped_damping.hpp"
#include "core/contact_table.hpp"
#include "core/discrete_restitution.hpp"

namespace pellet {

struct TimestepReport {
  double tc_min = 0;        // smallest contact duration (s)
  std::string tc_min_pair;  // which pair ("type 4 - type 4", "type 4 - wall 0")
  // Largest stable dt of the normal contact (s). Beyond it resting contacts oscillate with
  // growing amplitude; the clamped law caps that when they open, so a bed may rattle on or blow
  // up (tests/scene/test_run.cpp's wet scene ran to the end at 1.2 times it, not at 1.5).
  double dt_stable = 0;
  std::string stable_pair;
  // Largest stable dt of the sticking tangential spring (s). Beyond it the spring oscillates
  // with growing amplitude until Coulomb slip caps it (|F_t| <= mu F_n): spurious slip and spin,
  // not a blow-up, so a warning, not a refusal. With k_t = (2/7) k_n and model.md's eta_t it is
  // above dt_stable (by 5 % for e = 0.1); modes that several contacts share have lower limits.
  double dt_tangential = 0;
  std::string tangential_pair;
  // Largest stable dt of the fastest normal mode of a close-packed bed (s): the mode that
  // kPackedModeContacts contacts share, stable_dt(n k, m*, n eta). Between it and dt_stable a
  // single contact is stable but a packed bed of the smallest spheres rattles and boils
  // (tests/scene/test_extreme.cpp, Extreme.DenseBedRestsAtAutoDtBoilsUncapped). With the dashpot
  // cap this and the limits below are the cap's bound where it is the larger
  // (stable_dt_capped), t_c / 4.1 at e = 0.1.
  double dt_packed = 0;
  std::string packed_pair;
  // The same for the spin of a sphere held by kPackedModeContacts sticking contacts: stiffness
  // n k_t R^2 and damping n eta_t R^2 on I = 0.4 m R^2 (solid sphere), i.e.
  // stable_dt_spring(2.5 n k_t, m*, 2.5 n eta_t) (tests/core/test_clamped_damping.cpp,
  // FourContactSpinMatchesTangentialLimit): z = c_t / sqrt(0.4), overdamped (1.87 at e = 0.1),
  // so the dashpot sets it. e = 0.1: t_c / 13.1; e = 0.01: t_c / 18.5. Beyond it the spins of a
  // packed bed go into a slip limit cycle: a dense bed of 2 mm spheres rested at t_c / 13.8 and
  // rattled at t_c / 13 (rms speed 3e-4 m/s, the rotational energy 4 times the translational)
  // and t_c / 10 (2e-3 m/s).
  double dt_packed_spin = 0;
  std::string packed_spin_pair;
  // With rolling resistance (core/rolling_resistance.hpp): the rolling spring-dashpot's limit for
  // one contact, EpsdRolling::stable_dt (s); infinite without. With k_r = 2.25 k_n mu_r^2 R^2 it
  // lies above dt_stable unless mu_r is about 1 or more.
  double dt_rolling = INFINITY;
  std::string rolling_pair;
  std::vector<std::string> lines;  // one per pair: t_c and the stability limits
};

// Stability limit of the stepper's scheme for a damped linear normal contact (s), with
// w0 = sqrt(k / m*), z = eta / (2 sqrt(k m*)), h = w0 dt. Derived here from the step map; the
// contact's force at x(t+dt) enters the half kicks on both sides of it, so the velocity Verlet
// step is the leapfrog u' = u + dt a(x', v_d) on the half-step velocity u = v(t+dt/2).
//  - velocity = half_step (v_d = u): x' = x + dt u, u' = (1 - 2 h z) u - h^2 x'/dt (scaled), a
//    2 x 2 map of trace 2 - h^2 - 2 h z and determinant 1 - 2 h z; the Jury conditions reduce
//    to h^2 + 4 h z < 4 (the root l = -1): dt < (2 / w0) (sqrt(1 + z^2) - z). It is Belytschko
//    & Hughes' central-difference limit (e = 0.1, model.md's z = 0.59: 1.14 / w0).
//  - velocity = predicted (v_d = u + dt/2 a(t)): the map on (x, v, a) has the characteristic
//    polynomial l^3 - (2 - h^2 - 3 h z) l^2 + (1 - 4 h z) l + h z, whose root l = -1 is at
//    h^2 + 8 h z = 4: dt < (2 / w0) (sqrt(1 + 4 z^2) - 2 z), the same with 2 z for z: the
//    extrapolated velocity doubles the dashpot's effect (0.73 / w0 at z = 0.59).
// In the half-step map's terms, with d = dt eta / m the fraction of u the dashpot takes in a
// step, the limit is h^2 + 2 d < 4: (dt^2 / 4) k + (dt / 2) eta < m.
double stable_dt(double k, double mstar, double eta,
                 law::DashpotVelocity velocity = law::DashpotVelocity::half_step);

// With the dashpot cap (System::dashpot_cap, law::DashpotCap): each contact keeps
// (dt^2 / 4) k + (dt / 2) eta <= kDashpotCapFill m_split, so the bed as a whole keeps
// (dt^2 / 4) K + (dt / 2) D <= kDashpotCapFill M, which is stable (for one mode the limit above;
// checked on random non-commuting K and D, and against the Stepper in test_clamped_damping.cpp)
// whatever the damping, as long as the spring alone fits: dt <= 2 sqrt(kDashpotCapFill m_split
// / k). m_split: the contact's share of its bodies' masses, m* / n for a pair of equal spheres
// (or a sphere and a wall) that touch n contacts each, m* / (3.5 n) tangentially (solid
// spheres). e = 0.1 and n = 4: t_c / 4.1 for the normal modes and the spins alike, against
// t_c / 10.1 and t_c / 13.1 uncapped.
double stable_dt_capped(double k, double m_split);

// A mode that n contacts share (a sphere pressed by n contacts along one axis, or a lattice
// mode) has stiffness n k and damping n eta on the same mass: w0 and z sqrt(n) times one
// contact's, so its limit is stable_dt(n k, m*, n eta), the condition n (h^2 + 8 h z) < 4 in one
// contact's h and z: n (h^2 + 4 h z) < 4 with the half-step dashpot, n (h^2 + 8 h z) < 4 with
// the predicted one (tests/core/test_clamped_damping.cpp checks n = 2 and 4 against the
// Stepper). The fastest mode of a face-centred cubic packing with central springs (12
// contacts per sphere) has w^2 = 8 k / m, 4 times a pair's 2 k / m (the longitudinal mode at
// the zone boundary X); a random dense packing's fastest mode is slower (a monodisperse bed
// rested at t_c / 16 and boiled at t_c / 14 with the predicted dashpot, i.e. n between 2.9 and
// 3.4). e = 0.1, model.md's damping: t_c / 10.6 with the half-step dashpot (t_c / 10.1 with the
// damping re-derived for the discrete scheme at t_c / 10: t_c / 9.9), t_c / 19.2 with the
// predicted one.
constexpr double kPackedModeContacts = 4;

// The same for the sticking tangential spring-dashpot, whose elongation and dashpot always use
// the half-step velocity v(t+dt/2) (core/stepper.hpp): stable_dt's half-step limit,
// dt < (2 / w0) (sqrt(1 + z^2) - z), 2 / w0 undamped, ~1 / (z w0) for z >> 1. mstar: the tangential
// mass (2/7 m* for solid spheres). One contact: a sphere's spin couples to all its n contacts,
// whose mode has w0 and z sqrt(n) times larger, so a bed's limit falls ~1 / n for z >> 1.
double stable_dt_spring(double k, double mstar, double eta);

// Restitution the clamped law (normal force max(k delta - eta v_n, 0)) actually gives when eta
// is derived from `restitution` with law::damping_factor (exact for the unclamped law only):
// the closed form of clamped_damping.hpp at z = damping_factor(e) / 2. E.g. 0.1 -> 0.25,
// 0.5 -> 0.55, 0.9 -> 0.90.
double clamped_restitution(double restitution);

// Contact duration t_c (s) of material m at reduced mass mstar, as analyse_timestep takes it:
// the clamped contact's duration with Damping::exact_clamped and a clamped law, else model.md's.
double material_contact_duration(const law::PairMaterial& m, double mstar, law::Damping damping);

// type_mass: mass of each particle type (kg; the smallest of the type when they differ).
// damping: how the tables' normal damping was derived. Damping::model: t_c of model.md section 5
// (the unclamped law's half period, infinite when overdamped). Damping::exact_clamped (with a
// clamped law): the clamped contact's duration, up to the force reaching zero
// (law::clamped_contact_duration), finite for any damping.
// velocity: the stepper's dashpot velocity (System::dashpot), for the stability limits. The
// tables' cn gives the limits (the damping the stepper uses), their cn_law the contact durations.
// cap: the stepper caps its dashpots (System::dashpot_cap; half-step velocity only).
TimestepReport analyse_timestep(const ContactTable& table, const std::vector<double>& type_mass,
                                bool with_walls, law::Damping damping = law::Damping::model,
                                law::DashpotVelocity velocity = law::DashpotVelocity::half_step,
                                bool cap = false);

// The time step a scene runs with and the damping it uses. dt_given > 0: that dt; else dt = auto:
// t_c / steps_per_contact, but within the packed-bed limits (dt_packed, dt_packed_spin), which
// bind for restitutions below 0.1. discrete: the table's normal damping is re-derived for the
// scheme at that dt (derive_discrete_damping); it grows as dt shrinks and the limit shrinks with
// it, so dt = limit(dt) is met from above by a falling sequence. t_c is the continuous law's
// (cn_law), so dt = auto does not depend on the derived damping. Stopped at a limit, dt = auto
// keeps kPackedMargin below it: at the limit itself a mode that matches it neither grows nor
// decays.
constexpr double kPackedMargin = 0.95;
struct TimestepChoice {
  double dt = 0;
  bool limited = false;   // dt = auto stopped at a packed-bed limit
  TimestepReport report;  // of the table as derived (limits with the damping the stepper uses)
  std::vector<DiscreteDampingLine> damping;  // per material, when discrete
};
TimestepChoice choose_timestep(ContactTable& table, const std::vector<double>& type_mass,
                               bool with_walls, double dt_given, double steps_per_contact,
                               law::Damping damping, law::DashpotVelocity velocity, bool discrete,
                               bool cap = false);

}  // namespace pellet
