#include "scene/scene_model.hpp"

#include "liquid/bridge.hpp"

namespace pellet {

template class Stepper<NoCohesion, NoRolling>;
template class Stepper<NoCohesion, EpsdRolling>;
template class Stepper<BridgeCohesion, NoRolling>;
template class Stepper<BridgeCohesion, EpsdRolling>;
template class Stepper<BridgeCohesionDirect, NoRolling>;
template class Stepper<BridgeCohesionDirect, EpsdRolling>;

namespace {
// The closure and rupture of the scene's liquid keys, at a contact angle of theta_deg (degrees).
liquid::BridgeParams bridge_params(const Scene& sc, double theta_deg) {
  liquid::BridgeParams p;
  p.gamma = sc.liquid.surface_tension;
  p.theta = theta_deg * 3.14159265358979323846 / 180;
  // Both names were checked when the scene was loaded (scene_config.cpp).
  liquid::closure_from_name(sc.liquid.closure, &p.closure);
  liquid::rupture_from_name(sc.liquid.rupture, &p.rupture);
  return p;
}
}  // namespace

BridgeSetup bridge_setup(const Scene& sc, const BuiltScene& b) {
  BridgeSetup bs;
  bs.particle_params = bridge_params(sc, sc.liquid.contact_angle_deg);
  bs.wall_params = bridge_params(sc, sc.pan.contact_angle_deg);
  bs.bridge_fraction = sc.liquid.bridge_fraction;
  bs.type_radius = b.type_radius;
  for (double m : b.type_mass)
    bs.type_liquid.push_back(
        liquid::particle_liquid_volume(sc.liquid.water_content, m, sc.liquid.liquid_density));
  return bs;
}

}  // namespace pellet
