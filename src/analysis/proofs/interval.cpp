#include "vtolverify/analysis/proofs/interval.hpp"

#include <algorithm>

#include <arb.h>

#include <cmath>
#include <new>
#include <stdexcept>

namespace vtol {

static_assert(sizeof(arb_struct) <= 64, "Ball::storage_ must hold an arb_struct");

namespace {
thread_local long g_precision = Ball::kPrec;
}  // namespace

long Ball::precision() { return g_precision; }
Ball::Precision::Precision(long bits) : saved_(g_precision) { g_precision = std::max(bits, kPrec); }
Ball::Precision::~Precision() { g_precision = saved_; }

namespace {
arb_ptr A(void* p) { return static_cast<arb_ptr>(p); }
arb_srcptr A(const void* p) { return static_cast<arb_srcptr>(p); }
}  // namespace

void* Ball::raw() { return storage_; }
const void* Ball::raw() const { return storage_; }

Ball::Ball() { arb_init(A(raw())); }
Ball::Ball(double v) {
  if (!std::isfinite(v)) throw std::invalid_argument("Ball: non-finite value");
  arb_init(A(raw()));
  arb_set_d(A(raw()), v);
}
Ball::Ball(const Ball& o) {
  arb_init(A(raw()));
  arb_set(A(raw()), A(o.raw()));
}
Ball::Ball(Ball&& o) noexcept {
  arb_init(A(raw()));
  arb_swap(A(raw()), A(o.raw()));
}
Ball& Ball::operator=(const Ball& o) {
  if (this != &o) arb_set(A(raw()), A(o.raw()));
  return *this;
}
Ball& Ball::operator=(Ball&& o) noexcept {
  arb_swap(A(raw()), A(o.raw()));
  return *this;
}
Ball::~Ball() { arb_clear(A(raw())); }

Ball Ball::interval(double lo, double hi) {
  if (!std::isfinite(lo) || !std::isfinite(hi) || lo > hi) {
    throw std::invalid_argument("Ball::interval: need finite lo <= hi");
  }
  Ball b;
  arf_t a, c;
  arf_init(a);
  arf_init(c);
  arf_set_d(a, lo);
  arf_set_d(c, hi);
  arb_set_interval_arf(A(b.raw()), a, c, Ball::precision());
  arf_clear(a);
  arf_clear(c);
  return b;
}

namespace {
// One end of a ball, from Arb's bound `get` rounded to a double in direction `rnd`.
double end_of(arb_srcptr x, void (*get)(arf_t, const arb_t, slong), arf_rnd_t rnd) {
  arf_t u;
  arf_init(u);
  get(u, x, Ball::precision());
  const double d = arf_get_d(u, rnd);
  arf_clear(u);
  return d;
}
}  // namespace

double Ball::upper() const { return end_of(A(raw()), arb_get_ubound_arf, ARF_RND_CEIL); }
double Ball::lower() const { return end_of(A(raw()), arb_get_lbound_arf, ARF_RND_FLOOR); }
double Ball::mag() const { return end_of(A(raw()), arb_get_abs_ubound_arf, ARF_RND_CEIL); }
bool Ball::contains(double v) const {
  arf_t x;
  arf_init(x);
  arf_set_d(x, v);
  const bool in = arb_contains_arf(A(raw()), x) != 0;
  arf_clear(x);
  return in;
}
bool Ball::negative() const { return arb_is_negative(A(raw())) != 0; }
bool Ball::positive() const { return arb_is_positive(A(raw())) != 0; }
bool Ball::le(const Ball& o) const { return arb_le(A(raw()), A(o.raw())) != 0; }
std::string Ball::str() const {
  char* s = arb_get_str(A(raw()), 17, 0);
  std::string out(s);
  flint_free(s);
  return out;
}

Ball Ball::operator-() const {
  Ball r;
  arb_neg(A(r.raw()), A(raw()));
  return r;
}
Ball operator+(const Ball& a, const Ball& b) {
  Ball r;
  arb_add(A(r.raw()), A(a.raw()), A(b.raw()), Ball::precision());
  return r;
}
Ball operator-(const Ball& a, const Ball& b) {
  Ball r;
  arb_sub(A(r.raw()), A(a.raw()), A(b.raw()), Ball::precision());
  return r;
}
Ball operator*(const Ball& a, const Ball& b) {
  Ball r;
  arb_mul(A(r.raw()), A(a.raw()), A(b.raw()), Ball::precision());
  return r;
}
Ball operator/(const Ball& a, const Ball& b) {
  Ball r;
  arb_div(A(r.raw()), A(a.raw()), A(b.raw()), Ball::precision());  // b containing 0: an infinite ball
  return r;
}
Ball abs(const Ball& a) {
  Ball r;
  arb_abs(A(r.raw()), A(a.raw()));
  return r;
}
Ball sqrt(const Ball& a) {
  Ball r;
  arb_sqrt(A(r.raw()), A(a.raw()), Ball::precision());
  return r;
}
Ball sin(const Ball& a) {
  Ball r;
  arb_sin(A(r.raw()), A(a.raw()), Ball::precision());
  return r;
}
Ball cos(const Ball& a) {
  Ball r;
  arb_cos(A(r.raw()), A(a.raw()), Ball::precision());
  return r;
}
Ball tanh(const Ball& a) {
  Ball r;
  arb_tanh(A(r.raw()), A(a.raw()), Ball::precision());
  return r;
}
Ball exp(const Ball& a) {
  Ball r;
  arb_exp(A(r.raw()), A(a.raw()), Ball::precision());
  return r;
}
Ball log2_constant() {
  Ball r;
  arb_const_log2(A(r.raw()), Ball::precision());
  return r;
}
Ball hull(const Ball& a, const Ball& b) {
  Ball r;
  arb_union(A(r.raw()), A(a.raw()), A(b.raw()), Ball::precision());
  return r;
}
Ball max(const Ball& a, const Ball& b) {
  Ball r;
  arb_max(A(r.raw()), A(a.raw()), A(b.raw()), Ball::precision());
  return r;
}

}  // namespace vtol
