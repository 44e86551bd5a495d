// The restitution that the stepper's discrete scheme gives an isolated head-on collision, and
// the normal damping that makes it the continuous law's (model.md section 5: "the damping can be
// derived for the discrete scheme"). Scene option contact.discrete_damping.
//
// At a coarse dt the velocity Verlet step, with either dashpot velocity (DashpotVelocity), gives
// a restitution below the law's: at t_c/10, e = 0.1 with model.md's damping and the clamp (the
// law's restitution 0.253), 10.2 % low with the half-step dashpot, 11.9 % with the predicted one.
// The collision depends on dt only through h = dt sqrt(k / m*) and on the damping only through
// c (eta = c sqrt(m* k)), so it is simulated once per contact material in units where k = m* = 1
// with the engine's own law (law::spring_dashpot: clamp, first-step onset weighting) and
// kick-drift-kick step, and c is solved for by bisection. Where in a step the contact begins
// moves the restitution by O(dt / t_c), so the target is the mean over onset phases spread
// evenly over a step (kOnsetPhases, at their midpoints); the spread is reported.
#pragma once
#include <string>
#include <vector>

#include "core/contact_laws.hpp"
#include "core/contact_table.hpp"

namespace pellet::law {

constexpr int kOnsetPhases = 32;

struct DiscreteRestitution {
  double mean = 0, lo = 0, hi = 0;  // over the onset phases
};

// Head-on collision at h = dt sqrt(k / m*), damping factor c, with or without the clamp, the
// dashpot seeing `velocity`; the contact begins a fraction `phase` in (0, 1] of a step before a
// step's end (the gap closes at speed 1 from phase h). cap: the stepper's dashpot cap
// (System::dashpot_cap, law::DashpotCap) of a pair that touches nothing else (m_split = m*).
// Returns the separation speed over the approach speed.
double discrete_restitution_at_phase(double h, double c, bool clamp, DashpotVelocity velocity,
                                     double phase, bool cap = false);
DiscreteRestitution discrete_restitution(double h, double c, bool clamp, DashpotVelocity velocity,
                                         int phases = kOnsetPhases, bool cap = false);

// The damping factor c for which the mean restitution over the onset phases at h is `target`
// (bisection to 1e-13 in c), or NaN where none is: no damping gives even that little (h far
// too coarse), or no damping up to 64 times c_guess gives as little.
double discrete_damping_factor(double h, double target, bool clamp, DashpotVelocity velocity,
                               double c_guess, bool cap = false);

// The restitution of the continuous law of m (core/clamped_damping.hpp for the clamped one):
// what the discrete damping is derived to give.
double law_restitution(const PairMaterial& m);

}  // namespace pellet::law

namespace pellet {

// What derive_discrete_damping did to one material.
struct DiscreteDampingLine {
  std::string name;            // "type 4 - type 4", "type 4 - wall 0"
  double h = 0;                // w0 dt
  double cn_law = 0, cn = 0;   // the law's damping factor and the derived one (cn_law if none)
  double target = 0;           // the law's restitution
  law::DiscreteRestitution e;  // the discrete scheme's at cn, over the onset phases
  bool derived = false;        // false: no damping reaches the target at this h (law's kept)
};

// Sets each material's cn (pairs of particle types; with_walls: each wall material against each
// type) to the discrete damping factor at dt for its reduced mass (type_mass: kg per type; a
// wall's m* is the particle's mass), from its cn_law. Where none exists the law's is kept.
// cap: the stepper caps its dashpots (System::dashpot_cap).
std::vector<DiscreteDampingLine> derive_discrete_damping(ContactTable& table,
                                                         const std::vector<double>& type_mass,
                                                         bool with_walls, double dt,
                                                         law::DashpotVelocity velocity,
                                                         bool cap = false);

}  // namespace pellet
