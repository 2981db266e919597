// libFuzzer target: a valid model with fuzz-chosen entries overwritten either fails validation with
// one hfdem::Error or, if it passes, sets up and steps the flow modules without a memory error.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>

#include "../solver/grid_model.hpp"
#include "error.hpp"
#include "run.hpp"

using namespace hfdem;

namespace {
const Model& base() {
  static const Model m = test::grid_model(
      "[domain]\nrectangle = [0.0, 0.0, 1.0, 1.0]\n[mesh]\nsize = 0.25\n[physics]\npore_flow = true\n"
      "fracture_flow = true\n[[fracture]]\nfrom = [0.5, 0.25]\nto = [0.5, 0.75]\n"
      "[[boundary]]\nside = \"left\"\npore_pressure = 1.0\n",
      4, 4, 2, 1, 3);
  return m;
}
template <class T>
void poke(std::vector<T>& v, std::uint32_t at, std::int32_t value) {
  if (!v.empty()) v[at % v.size()] = static_cast<T>(value);
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Model m = base();
  // Each 9-byte record: which array, which entry, which value.
  for (std::size_t i = 0; i + 9 <= size; i += 9) {
    std::uint32_t at;
    std::int32_t value;
    std::memcpy(&at, data + i + 1, 4);
    std::memcpy(&value, data + i + 5, 4);
    switch (data[i] % 12) {
      case 0: poke(m.tri_vertex, at, value); break;
      case 1: poke(m.tri_pore, at, value); break;
      case 2: poke(m.joint_tri, at, value); break;
      case 3: poke(m.bedge_side, at, value); break;
      case 4: poke(m.pore_corner_begin, at, value); break;
      case 5: poke(m.pore_corner, at, value); break;
      case 6: poke(m.fseg_node, at, value); break;
      case 7: poke(m.fseg_face_pore, at, value); break;
      case 8: poke(m.fnode_seg_begin, at, value); break;
      case 9: poke(m.fnode_seg, at, value); break;
      case 10: poke(m.fseg_fracture, at, value); break;
      default: if (!m.pore_vertex.empty()) m.pore_vertex.pop_back(); break;
    }
  }
  try {
    validate_model(m, "fuzz.h5");
    Setups su;
    State<Cpu> st = make_state<Cpu>(m, &su);
    auto& pr = *st.pore;
    auto& fr = *st.fracture;
    pore_flow::compute_inflow(Cpu{}, pr.triangles(), pr.nodes().pressure, pr.q_corner.span(), 0.0);
    fracture_flow::segment_fluxes(Cpu{}, fr.segments(), fr.pressure.cspan(), pr.pressure.cspan(), fr.q.span(), fr.ex.span());
    fracture_flow::update_pressure(Cpu{}, fr.nodes(), fr.segments(), fr.q.cspan(), fr.ex.cspan(), fr.bulk_modulus, 1e-9);
    pore_flow::update_pressure(Cpu{}, pr.nodes(), pr.q_corner.cspan(), fr.ex.cspan(), 1e-9);
  } catch (const Error&) {
  }
  return 0;
}
