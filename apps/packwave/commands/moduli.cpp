// `packwave moduli FILE`: elastic moduli and sound velocities from the contact
// stiffness matrix (elasticity/stiffness.hpp), optionally strain probes.
#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <optional>
#include <sstream>

#include "core/parse.hpp"
#include "elasticity/christoffel.hpp"
#include "packwave/commands/commands.hpp"
#include "session/moduli.hpp"
#include "session/setup.hpp"

namespace packwave::cli {

namespace {

const std::string kDirectionForm = "a direction nx,ny,nz (three numbers, not all 0)";

struct ModuliCommand : Command {
  std::string file;
  bool probe = false;
  bool no_geometric = false;
  bool no_tangential = false;
  std::vector<std::string> directions;

  void add_to(CLI::App& app, Common& common) override {
    sub_ = app.add_subcommand(
        "moduli", "elastic moduli and sound velocities of an equilibrium packing (stiffness matrix)");
    sub_->add_option("FILE", file,
                     "packwave state (.pwstate) or LAMMPS data file of a packing in equilibrium")
        ->required()
        ->check(existing_file());
    sub_->add_flag("--probe", probe,
                   "also measure the static moduli by strain probes in the dynamics (slow)");
    sub_->add_flag("--no-geometric", no_geometric, "leave out the geometric term of the pre-existing forces");
    sub_->add_flag("--no-tangential", no_tangential, "leave out the tangential stiffness K_T");
    sub_->add_option(
            "--direction", directions,
            "also the wave velocities along nx,ny,nz (Christoffel equation of the full C; repeatable)")
        ->check(CLI::Validator(
            [](std::string& text) {
              Vec3 n;
              return parse_triple(text, n, false, kDirectionForm);
            },
            "NX,NY,NZ", ""));
    add_common(sub_, common);
  }

  int run(const Common& common) override {
    Config cfg = load_common(common);
    if (no_geometric) cfg.elasticity.stiffness.geometric = false;
    if (no_tangential) cfg.elasticity.stiffness.tangential = false;
    session::ModuliRequest request;
    request.probe = probe;
    request.state = file;
    for (const auto& d : directions) {
      Vec3 n;
      (void)parse_triple(d, n, false, kDirectionForm);
      request.directions.push_back(n);
    }
    const Simulation sim = read_packing(file, cfg, static_cast<int>(cfg.run.threads));
    const session::ModuliResult r = session::moduli(sim, cfg, request);
    const Moduli& m = r.moduli;
    if (common.json) {
      Json j = r.json;
      j["file"] = file;
      print_json(j);
    } else if (r.piston) {
      print_piston_text(*r.piston, r.json);
    } else {
      print_text(m, r.stats, r.probe);
      for (const WaveVelocities& w : r.velocities)
        fmt::print("along ({:.3f}, {:.3f}, {:.3f})  P {:.2f}  S1 {:.2f}  S2 {:.2f} m/s\n", w.direction.x(),
                   w.direction.y(), w.direction.z(), w.p, w.s1, w.s2);
      if (has_moduli(m.status))
        fmt::print("anisotropy index    {:.4g}  (0 for an isotropic C; docs/physics.md)\n",
                   anisotropy_index(m.stiffness));
    }
    const StiffnessSolve& solve = r.piston ? static_cast<const StiffnessSolve&>(*r.piston) : m;
    if (!has_moduli(solve.status))
      std::fprintf(stderr, "packwave: no moduli for %s: %s\n", file.c_str(), solve.message.c_str());
    return r.exit_code();
  }

  void print_piston_text(const PistonStiffness& m, const Json& j) const {
    fmt::print("file                {}\n", file);
    fmt::print("sample              between pistons: H {:.6g} m, A {:.6g} m^2, sigma_top {:.6g} Pa\n",
               m.sample.height, m.sample.area, j["sigma_top"].get<double>());
    fmt::print("status              {}{}\n", to_string(m.status), m.message.empty() ? "" : ": " + m.message);
    if (has_moduli(m.status)) {
      fmt::print("constrained M       {:.6g} Pa   (affine {:.6g})\n", m.modulus, m.modulus_affine);
      fmt::print("piston's shear G_p  {:.6g} Pa   (affine {:.6g})\n", m.shear_modulus,
                 m.shear_modulus_affine);
      fmt::print("density rho         {:.6g} kg/m^3\n", m.sample.density);
      fmt::print("sqrt(M/rho), sqrt(G_p/rho)  {:.2f} m/s, {:.2f} m/s\n", m.v_p, m.v_s);
    }
    fmt::print(
        "network             {} grains ({} left out), {} contacts, {} wall contacts ({} the piston's), "
        "{} unknowns, {} floppy modes\n",
        m.grains, m.removed_grains, m.contacts, m.wall_contacts, m.piston_contacts, m.unknowns,
        m.floppy_modes);
    fmt::print("solve               {:.3f} s, relative residual {:.2e}\n", m.solve_seconds, m.residual);
  }

  void print_text(const Moduli& m, const PackingStats& s, const std::optional<LinearProbeResult>& pr) const {
    fmt::print("file                {}\n", file);
    fmt::print("pressure            {:.6g} Pa   Phi {:.5f}   z* {:.4f}\n", s.pressure, s.phi, s.z_star);
    fmt::print("status              {}{}\n", to_string(m.status), m.message.empty() ? "" : ": " + m.message);
    if (has_moduli(m.status)) {
      fmt::print("bulk modulus B      {:.6g} Pa   (Voigt {:.6g}, EMT {:.6g})\n", m.bulk, m.bulk_voigt,
                 m.bulk_emt);
      fmt::print("shear modulus G     {:.6g} Pa   (Voigt {:.6g}, EMT {:.6g})\n", m.shear, m.shear_voigt,
                 m.shear_emt);
      fmt::print("density rho         {:.6g} kg/m^3\n", m.density);
      fmt::print("V_P, V_S            {:.2f} m/s, {:.2f} m/s\n", m.v_p, m.v_s);
      fmt::print("C (Pa)\n");
      for (int r = 0; r < 6; ++r)
        fmt::print("  {:>12.5g} {:>12.5g} {:>12.5g} {:>12.5g} {:>12.5g} {:>12.5g}\n", m.stiffness(r, 0),
                   m.stiffness(r, 1), m.stiffness(r, 2), m.stiffness(r, 3), m.stiffness(r, 4),
                   m.stiffness(r, 5));
    }
    fmt::print("network             {} grains ({} left out), {} contacts, {} unknowns, {} floppy modes\n",
               m.grains, m.removed_grains, m.contacts, m.unknowns, m.floppy_modes);
    fmt::print("solve               {:.3f} s, relative residual {:.2e}\n", m.solve_seconds, m.residual);
    if (pr && pr->converged && pr->linear) {
      fmt::print(
          "strain probes       B {:.6g} Pa, G {:.6g} Pa (strain {:.3g} = {:.3g} h/a, linear within {:.2g}, "
          "undone within {:.2g}, {} steps)\n",
          bulk_modulus_of(pr->stiffness), shear_modulus_of(pr->stiffness), pr->strain,
          pr->strain / pr->mean_deflection, pr->nonlinearity, pr->irreversibility, pr->steps);
      fmt::print("  one-sided B       {:.6g} Pa stretched, {:.6g} Pa compressed (docs/physics.md)\n",
                 bulk_modulus_of(pr->stiffness_sides[0]), bulk_modulus_of(pr->stiffness_sides[1]));
    } else if (pr) {
      fmt::print("strain probes       no modulus: {}\n", pr->message);
    }
  }
};

}  // namespace

std::unique_ptr<Command> make_moduli_command() { return std::make_unique<ModuliCommand>(); }

}  // namespace packwave::cli
