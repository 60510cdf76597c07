// The overload set of lambdas that std::visit takes: std::visit(Overloaded{f, g}, variant).
#pragma once

namespace ddmr {

/// Inherits the call operators of every lambda given.
template <class... F>
struct Overloaded : F... {
  using F::operator()...;
};
template <class... F>
Overloaded(F...) -> Overloaded<F...>;

}  // namespace ddmr
