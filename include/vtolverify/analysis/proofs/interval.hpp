#pragma once
// Outward-rounded real arithmetic for the certificates (certificate.hpp): a thin value type
// over an Arb ball (FLINT's arb_t, midpoint and radius). Every operation returns a ball that
// contains the exact result of the operation applied to any points of its operands, and the
// elementary functions (sqrt, sin, cos, tanh) are Arb's, whose enclosures are guaranteed
// (unlike libm's, or Boost.Interval's over glibc). Conversions to double round outward:
// upper() is >= every point of the ball, lower() is <=.
//
// A Ball made from a double holds that double exactly. Decimal constants that are not
// doubles (0.1, say) must not be passed through a double when the exact decimal matters:
// the scenario's values are doubles, so here they are exact inputs.
#include <string>

namespace vtol {

class Ball {
 public:
  static constexpr long kPrec = 128;  // bits of the midpoint, unless a Precision scope raises it
  /// Within its lifetime, this thread's operations round their midpoints to `bits` (>= kPrec):
  /// for long recursions whose radius grows by the wrapping effect (outer_enclosure.cpp).
  class Precision {
   public:
    explicit Precision(long bits);
    ~Precision();
    Precision(const Precision&) = delete;
    Precision& operator=(const Precision&) = delete;

   private:
    long saved_;
  };
  static long precision();  // this thread's midpoint bits now

  Ball();                    // 0
  explicit Ball(double v);   // exactly v
  Ball(const Ball& o);
  Ball(Ball&& o) noexcept;
  Ball& operator=(const Ball& o);
  Ball& operator=(Ball&& o) noexcept;
  ~Ball();

  /// The smallest ball Arb builds around [lo, hi] (lo <= hi).
  static Ball interval(double lo, double hi);
  /// [-r, r], r >= 0.
  static Ball symmetric(double r) { return interval(-r, r); }

  double upper() const;  // >= sup of the ball (rounded towards +inf)
  double lower() const;  // <= inf of the ball (rounded towards -inf)
  /// sup |x| over the ball, rounded up.
  double mag() const;
  bool contains(double v) const;
  /// Every point of the ball is < 0, > 0, <= o's every point (strict proofs, not estimates).
  bool negative() const;
  bool positive() const;
  bool le(const Ball& o) const;
  std::string str() const;

  Ball operator-() const;
  friend Ball operator+(const Ball& a, const Ball& b);
  friend Ball operator-(const Ball& a, const Ball& b);
  friend Ball operator*(const Ball& a, const Ball& b);
  friend Ball operator/(const Ball& a, const Ball& b);
  Ball& operator+=(const Ball& b) { return *this = *this + b; }
  Ball& operator*=(const Ball& b) { return *this = *this * b; }

  friend Ball abs(const Ball& a);
  friend Ball sqrt(const Ball& a);
  friend Ball sin(const Ball& a);
  friend Ball cos(const Ball& a);
  friend Ball tanh(const Ball& a);
  friend Ball exp(const Ball& a);
  friend Ball log2_constant();  // declared below too: it takes no Ball, so no lookup finds the friend alone
  /// The ball enclosing both (the hull).
  friend Ball hull(const Ball& a, const Ball& b);
  friend Ball max(const Ball& a, const Ball& b);

 private:
  struct Impl;
  // An arb_struct is 6 machine words; kept opaque so that Arb's headers stay in the .cpp.
  alignas(8) unsigned char storage_[64];
  void* raw();
  const void* raw() const;
};

/// sup |x| over a ball as a Ball (exactly the rounded-up magnitude, a point).
inline Ball mag_ball(const Ball& a) { return Ball(a.mag()); }
/// ln 2, enclosed at the thread's precision.
Ball log2_constant();

}  // namespace vtol
