#include "io/lammps_data.hpp"

#include <fmt/format.h>
#include <Eigen/QR>
#include <charconv>
#include <cmath>
#include <sstream>

#include "core/errors.hpp"
#include "io/atomic_file.hpp"

namespace packwave {

namespace {

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::istringstream ss(line);
  std::string w;
  while (ss >> w) out.push_back(w);
  return out;
}

double number(const std::string& w, const std::string& source, int line, const char* what) {
  double v = 0.0;
  const auto* end = w.data() + w.size();
  const auto res = std::from_chars(w.data(), end, v);
  if (res.ec != std::errc() || res.ptr != end || !std::isfinite(v))
    throw InputError(fmt::format("{}:{}: expected a finite number for {}, got '{}'", source, line, what, w));
  return v;
}

long integer(const std::string& w, const std::string& source, int line, const char* what) {
  long v = 0;
  const auto* end = w.data() + w.size();
  const auto res = std::from_chars(w.data(), end, v);
  if (res.ec != std::errc() || res.ptr != end)
    throw InputError(fmt::format("{}:{}: expected an integer for {}, got '{}'", source, line, what, w));
  return v;
}

/// What parse_lammps_data() has read of a data file, line by line: the header
/// (atom count, box, tilts), then the 'Atoms # sphere' and 'Velocities'
/// sections (other sections are skipped).
class LammpsReader {
 public:
  LammpsReader(const std::string& text, const std::string& source) : text_(text), source_(source) {}

  /// Line `lineno` (`line`, its words without the comment in `words`).
  void read(const std::string& line, const std::vector<std::string>& words, int lineno) {
    const std::string& w0 = words[0];
    const bool is_section_header = std::isalpha(static_cast<unsigned char>(w0[0])) != 0;
    if (is_section_header)
      section_header(line, w0, lineno);
    else if (section_.empty())
      header_line(line, words, lineno);
    else if (section_ == "Atoms")
      atom_line(words, lineno);
    else if (section_ == "Velocities")
      velocity_line(words, lineno);
  }

  /// The packing, after every line: its cell and reduced coordinates, once the
  /// header and every atom are there.
  LammpsPacking finish() {
    if (natoms_ < 0) throw InputError(source_ + ": no 'N atoms' line in the header");
    for (int k = 0; k < 3; ++k)
      if (!have_box_[k])
        throw InputError(
            fmt::format("{}: no '{}lo {}hi' line in the header", source_, char('x' + k), char('x' + k)));
    for (long k = 0; k < natoms_; ++k)
      if (!seen_atom_[k])
        throw InputError(
            fmt::format("{}: atom {} is missing from the 'Atoms' section (truncated file?)", source_, k + 1));
    const Mat3 h = box();
    out_.cell = PeriodicCell(h);
    const Vec3 origin(lo_[0], lo_[1], lo_[2]);
    out_.reduced.resize(natoms_);
    for (long k = 0; k < natoms_; ++k) {
      out_.reduced[k] = out_.cell.to_reduced(cart_[k] - origin);
      // LAMMPS writes atoms inside the box or a few images out (image flags);
      // farther is a broken file (and would overflow the image counts).
      if (!(out_.reduced[k].cwiseAbs().maxCoeff() < 1e6) || !(h.determinant() > 0.0))
        throw InputError(
            fmt::format("{}: atom {} lies {} box lengths away from the box (or the box is empty)", source_,
                        k + 1, out_.reduced[k].cwiseAbs().maxCoeff()));
    }
    return std::move(out_);
  }

 private:
  /// The cell matrix H of the box lines and the tilts (LAMMPS's convention:
  /// upper triangular).
  [[nodiscard]] Mat3 box() const {
    Mat3 h;
    h << hi_[0] - lo_[0], xy_, xz_, 0, hi_[1] - lo_[1], yz_, 0, 0, hi_[2] - lo_[2];
    return h;
  }

  /// A section's name starts a section; only atom style sphere is read.
  void section_header(const std::string& line, const std::string& w0, int lineno) {
    section_ = w0;
    if (section_ == "Atoms") {
      if (natoms_ < 0)
        throw InputError(fmt::format("{}:{}: 'Atoms' before the 'atoms' count", source_, lineno));
      const auto raw = split(line);
      if (raw.size() >= 3 && raw[1] == "#" && raw[2] != "sphere")
        throw InputError(
            fmt::format("{}:{}: atom style '{}' is not supported (expected "
                        "'sphere')",
                        source_, lineno, raw[2]));
    } else if (section_ != "Velocities") {
      // Masses, Pair Coeffs, ...: skipped.
    }
  }

  /// A header line: 'N atoms', 'lo hi xlo xhi' (and y, z), 'xy xz yz xy xz yz';
  /// others are skipped.
  void header_line(const std::string& line, const std::vector<std::string>& words, int lineno) {
    const std::string& w0 = words[0];
    if (words.size() == 2 && words[1] == "atoms") {
      natoms_ = integer(w0, source_, lineno, "the number of atoms");
      if (natoms_ <= 0 || natoms_ > (1L << 31))
        throw InputError(fmt::format("{}:{}: the number of atoms must be positive", source_, lineno));
      // Each atom needs a line of several characters: a count larger than
      // the text is an error, not a huge allocation (found by
      // fuzz/fuzz_lammps.cpp); a merely truncated file still gets the
      // friendlier "atom k is missing" below.
      if (static_cast<size_t>(natoms_) > text_.size())
        throw InputError(fmt::format("{}:{}: {} atoms announced, but the file is too short to hold them",
                                     source_, lineno, natoms_));
      out_.radius.assign(natoms_, 0.0);
      out_.density.assign(natoms_, 0.0);
      cart_.assign(natoms_, Vec3::Zero());
      out_.velocity.assign(natoms_, Vec3::Zero());
      out_.omega.assign(natoms_, Vec3::Zero());
      seen_atom_.assign(natoms_, 0);
      seen_vel_.assign(natoms_, 0);
    } else if (words.size() == 4 && words[2].size() == 3 && words[2][1] == 'l' && words[2][2] == 'o') {
      const int k = words[2][0] - 'x';
      if (k < 0 || k > 2 || words[3] != std::string(1, char('x' + k)) + "hi")
        throw InputError(fmt::format("{}:{}: malformed box line '{}'", source_, lineno, line));
      lo_[k] = number(words[0], source_, lineno, "the box lower bound");
      hi_[k] = number(words[1], source_, lineno, "the box upper bound");
      if (!(hi_[k] > lo_[k]))
        throw InputError(fmt::format("{}:{}: box upper bound must exceed the lower bound", source_, lineno));
      have_box_[k] = true;
    } else if (words.size() == 6 && words[3] == "xy" && words[4] == "xz" && words[5] == "yz") {
      xy_ = number(words[0], source_, lineno, "xy");
      xz_ = number(words[1], source_, lineno, "xz");
      yz_ = number(words[2], source_, lineno, "yz");
    }
  }

  /// An 'Atoms # sphere' line: id type diameter density x y z [ix iy iz].
  void atom_line(const std::vector<std::string>& words, int lineno) {
    if (words.size() != 7 && words.size() != 10)
      throw InputError(
          fmt::format("{}:{}: an 'Atoms # sphere' line has 7 or 10 columns (id type "
                      "diameter density x y z [ix iy iz]), got {}",
                      source_, lineno, words.size()));
    const long id = integer(words[0], source_, lineno, "the atom id");
    if (id < 1 || id > natoms_)
      throw InputError(fmt::format("{}:{}: atom id {} out of range 1..{}", source_, lineno, id, natoms_));
    if (seen_atom_[id - 1])
      throw InputError(fmt::format("{}:{}: atom id {} appears twice", source_, lineno, id));
    seen_atom_[id - 1] = 1;
    const double d = number(words[2], source_, lineno, "the diameter");
    const double rho = number(words[3], source_, lineno, "the density");
    if (!(d > 0.0))
      throw InputError(fmt::format("{}:{}: diameter must be positive, got {}", source_, lineno, d));
    if (!(rho > 0.0))
      throw InputError(fmt::format("{}:{}: density must be positive, got {}", source_, lineno, rho));
    out_.radius[id - 1] = 0.5 * d;
    out_.density[id - 1] = rho;
    Vec3 x(number(words[4], source_, lineno, "x"), number(words[5], source_, lineno, "y"),
           number(words[6], source_, lineno, "z"));
    if (words.size() == 10) {
      // Image flags: unwrap so that the reduced coordinate is continuous.
      const Vec3 img(double(integer(words[7], source_, lineno, "ix")),
                     double(integer(words[8], source_, lineno, "iy")),
                     double(integer(words[9], source_, lineno, "iz")));
      const Mat3 h = box();
      x += h * img;
    }
    cart_[id - 1] = x;
  }

  /// A 'Velocities' line of atom style sphere: id vx vy vz wx wy wz.
  void velocity_line(const std::vector<std::string>& words, int lineno) {
    if (words.size() != 7)
      throw InputError(
          fmt::format("{}:{}: a 'Velocities' line of atom style sphere has 7 "
                      "columns (id vx vy vz wx wy wz), got {}",
                      source_, lineno, words.size()));
    const long id = integer(words[0], source_, lineno, "the atom id");
    if (id < 1 || id > natoms_)
      throw InputError(fmt::format("{}:{}: atom id {} out of range 1..{}", source_, lineno, id, natoms_));
    seen_vel_[id - 1] = 1;
    out_.velocity[id - 1] =
        Vec3(number(words[1], source_, lineno, "vx"), number(words[2], source_, lineno, "vy"),
             number(words[3], source_, lineno, "vz"));
    out_.omega[id - 1] =
        Vec3(number(words[4], source_, lineno, "wx"), number(words[5], source_, lineno, "wy"),
             number(words[6], source_, lineno, "wz"));
  }

  const std::string& text_;
  const std::string& source_;
  std::string section_;  // the current section; empty in the header
  long natoms_ = -1;
  double lo_[3] = {0, 0, 0}, hi_[3] = {0, 0, 0};
  bool have_box_[3] = {false, false, false};
  double xy_ = 0, xz_ = 0, yz_ = 0;
  std::vector<char> seen_atom_;
  std::vector<char> seen_vel_;
  std::vector<Vec3> cart_;  // Cartesian positions, unwrapped by the image flags
  LammpsPacking out_;
};

}  // namespace

LammpsPacking parse_lammps_data(const std::string& text, const std::string& source) {
  std::istringstream in(text);
  std::string line;
  int lineno = 0;
  std::getline(in, line);  // the first line is a comment
  ++lineno;
  LammpsReader reader(text, source);
  auto strip = [](std::string s) {
    const auto hash = s.find('#');
    if (hash != std::string::npos) s.erase(hash);
    return s;
  };
  while (std::getline(in, line)) {
    ++lineno;
    const auto words = split(strip(line));
    if (words.empty()) continue;
    reader.read(line, words, lineno);
  }
  return reader.finish();
}

LammpsPacking read_lammps_data(const std::filesystem::path& path) {
  return parse_lammps_data(read_file(path), path.string());
}

Grains grains_from_lammps(const LammpsPacking& p) {
  Grains g;
  const size_t n = p.radius.size();
  g.radius = p.radius;
  g.mass.resize(n);
  g.inertia.resize(n);
  for (size_t k = 0; k < n; ++k) {
    Material m;  // only the density matters for the mass and inertia
    m.density = p.density[k];
    g.mass[k] = m.sphere_mass(p.radius[k]);
    g.inertia[k] = m.sphere_inertia(p.radius[k]);
  }
  g.reduced = p.reduced;
  g.velocity = p.velocity;
  g.omega = p.omega;
  g.force.assign(n, Vec3::Zero());
  g.torque.assign(n, Vec3::Zero());
  return g;
}

std::string format_lammps_data(const Simulation& sim) {
  // Rotate H to LAMMPS's upper-triangular form: H = Q R with diag(R) > 0.
  const Mat3& h = sim.cell().matrix();
  Eigen::HouseholderQR<Mat3> qr(h);
  Mat3 q = qr.householderQ();
  Mat3 r = qr.matrixQR().triangularView<Eigen::Upper>();
  for (int k = 0; k < 3; ++k)
    if (r(k, k) < 0.0) {
      r.row(k) *= -1.0;
      q.col(k) *= -1.0;
    }
  const Mat3 rot = q.transpose();
  const Grains& g = sim.grains();
  std::string out = fmt::format(
      "LAMMPS data file written by packwave (step {})\n\n{} atoms\n1 atom types\n\n", sim.step(), g.size());
  out += fmt::format("0 {:.17g} xlo xhi\n0 {:.17g} ylo yhi\n0 {:.17g} zlo zhi\n", r(0, 0), r(1, 1), r(2, 2));
  if (r(0, 1) != 0.0 || r(0, 2) != 0.0 || r(1, 2) != 0.0)
    out += fmt::format("{:.17g} {:.17g} {:.17g} xy xz yz\n", r(0, 1), r(0, 2), r(1, 2));
  out += "\nAtoms # sphere\n\n";
  for (Index k = 0; k < g.size(); ++k) {
    Vec3 s = g.reduced[k];
    int img[3];
    for (int a = 0; a < 3; ++a) img[a] = 0;
    for (int a = 0; a < 3; ++a) {
      const double f = std::floor(s[a]);
      s[a] -= f;
      img[a] = static_cast<int>(f);
    }
    const Vec3 x = r * s;
    const double rad = g.radius[k];
    const double rho = g.mass[k] / sphere_volume(rad);
    out += fmt::format("{} 1 {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {} {} {}\n", k + 1, 2.0 * rad, rho, x[0],
                       x[1], x[2], img[0], img[1], img[2]);
  }
  out += "\nVelocities\n\n";
  for (Index k = 0; k < g.size(); ++k) {
    const Vec3 v = rot * g.velocity[k];
    const Vec3 w = rot * g.omega[k];
    out += fmt::format("{} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g}\n", k + 1, v[0], v[1], v[2], w[0],
                       w[1], w[2]);
  }
  return out;
}

void write_lammps_data(const std::filesystem::path& path, const Simulation& sim) {
  write_file_atomically(path, format_lammps_data(sim));
}

}  // namespace packwave
