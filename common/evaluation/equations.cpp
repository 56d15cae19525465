#include "common/evaluation/equations.h"

#include <algorithm>

#include "common/base/error.h"

namespace ca {

int Monomial::degree() const {
  int d = 0;
  while (d < kMaxDegree && ((key_ >> (8 * d)) & 0xffu) != 0) ++d;
  return d;
}

bool Monomial::times(int variable, Monomial* product) const {
  CA_CHECK(variable >= 0 && variable < kMaxVariables);
  const int d = degree();
  if (d == kMaxDegree) return false;
  std::array<std::uint8_t, kMaxDegree> slots{};
  for (int k = 0; k < d; ++k) slots[k] = static_cast<std::uint8_t>((key_ >> (8 * k)) & 0xffu);
  slots[d] = static_cast<std::uint8_t>(variable + 1);
  std::sort(slots.begin(), slots.begin() + d + 1);
  std::uint64_t key = 0;
  for (int k = 0; k <= d; ++k) key |= static_cast<std::uint64_t>(slots[k]) << (8 * k);
  *product = Monomial(key);
  return true;
}

bool Monomial::times(Monomial other, Monomial* product) const {
  Monomial result = *this;
  for (int k = 0; k < other.degree(); ++k) {
    if (!result.times(other.factor(k), &result)) return false;
  }
  *product = result;
  return true;
}

Rgb Monomial::evaluate(const std::vector<Rgb>& variable_values) const {
  Rgb value(1, 1, 1);
  for (int k = 0; k < degree(); ++k) value = value * variable_values[factor(k)];
  return value;
}

std::string Monomial::str(const std::vector<std::string>& variable_names) const {
  if (degree() == 0) return "1";
  std::string s;
  for (int k = 0; k < degree();) {
    int power = 1;
    while (k + power < degree() && factor(k + power) == factor(k)) ++power;
    if (!s.empty()) s += "·";
    s += variable_names[factor(k)];
    if (power > 1) {
      s += '^';
      s += std::to_string(power);
    }
    k += power;
  }
  return s;
}

}  // namespace ca
