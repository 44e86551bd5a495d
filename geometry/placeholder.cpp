// placeholder until the STL reader lands
namespace pellet { int geometry_placeholder_symbol = 0; }
