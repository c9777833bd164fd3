// A downstream program: links the installed truckmpc and uses its public API.
#include <cstdio>

#include <truckmpc/common/types.hpp>

int main() {
  const double a = truckmpc::wrapAngle(3.0 * truckmpc::kPi);
  std::printf("wrapAngle(3 pi) = %.6f\n", a);
  return (a > 3.14 && a <= truckmpc::kPi) ? 0 : 1;
}
