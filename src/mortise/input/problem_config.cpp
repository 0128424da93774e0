#include "mortise/input/problem_config.h"

#include <algorithm>
#include <cmath>

namespace mortise::input {

bool Check::passes(double value) const {
  const double tolerance = std::max(abs_tol, rel_tol * std::abs(expect));
  return std::abs(value - expect) <= tolerance;  // false for NaN
}

std::string_view name(CheckQuantity quantity) {
  switch (quantity) {
    case CheckQuantity::displacement:
      return "displacement";
    case CheckQuantity::stress:
      return "stress";
    case CheckQuantity::reaction:
      return "reaction";
    case CheckQuantity::interface_jump:
      return "interface_jump";
    case CheckQuantity::contact_traction:
      return "contact_traction";
    case CheckQuantity::line_traction:
      return "line_traction";
    case CheckQuantity::slave_contact_force:
      return "slave_contact_force";
    case CheckQuantity::master_contact_force:
      return "master_contact_force";
    case CheckQuantity::normal_gap:
      return "normal_gap";
    case CheckQuantity::mortar_gap:
      return "mortar_gap";
    case CheckQuantity::penetration:
      return "penetration";
    case CheckQuantity::active_nodes:
      return "active_nodes";
    case CheckQuantity::equilibrium:
      return "equilibrium";
  }
  return "?";
}

bool is_scalar(CheckQuantity quantity) {
  return quantity == CheckQuantity::normal_gap || quantity == CheckQuantity::mortar_gap ||
         quantity == CheckQuantity::penetration || quantity == CheckQuantity::active_nodes ||
         quantity == CheckQuantity::equilibrium;
}

bool is_contact_quantity(CheckQuantity quantity) {
  switch (quantity) {
    case CheckQuantity::contact_traction:
    case CheckQuantity::line_traction:
    case CheckQuantity::slave_contact_force:
    case CheckQuantity::master_contact_force:
    case CheckQuantity::normal_gap:
    case CheckQuantity::mortar_gap:
    case CheckQuantity::penetration:
    case CheckQuantity::active_nodes:
      return true;
    default:
      return false;
  }
}

std::string_view name(CheckComponent component) {
  switch (component) {
    case CheckComponent::x:
      return "x";
    case CheckComponent::y:
      return "y";
    case CheckComponent::z:
      return "z";
    case CheckComponent::magnitude:
      return "magnitude";
    case CheckComponent::xx:
      return "xx";
    case CheckComponent::yy:
      return "yy";
    case CheckComponent::zz:
      return "zz";
    case CheckComponent::xy:
      return "xy";
    case CheckComponent::yz:
      return "yz";
    case CheckComponent::xz:
      return "xz";
    case CheckComponent::von_mises:
      return "von_mises";
    case CheckComponent::normal:
      return "normal";
    case CheckComponent::value:
      return "value";
  }
  return "?";
}

std::string_view name(CheckReduction reduction) {
  switch (reduction) {
    case CheckReduction::all:
      return "all";
    case CheckReduction::max:
      return "max";
    case CheckReduction::min:
      return "min";
    case CheckReduction::mean:
      return "mean";
    case CheckReduction::max_abs:
      return "max_abs";
    case CheckReduction::sum:
      return "sum";
    case CheckReduction::spread:
      return "spread";
  }
  return "?";
}

std::string_view name(CheckLocation location) {
  switch (location) {
    case CheckLocation::nodes:
      return "nodes";
    case CheckLocation::quadrature_points:
      return "quadrature_points";
  }
  return "?";
}

std::string_view name(InterfaceKind kind) {
  switch (kind) {
    case InterfaceKind::tying:
      return "tying";
    case InterfaceKind::contact:
      return "contact";
  }
  return "?";
}

int component_index(CheckComponent component) {
  switch (component) {
    case CheckComponent::x:
    case CheckComponent::xx:
      return 0;
    case CheckComponent::y:
    case CheckComponent::yy:
      return 1;
    case CheckComponent::z:
    case CheckComponent::zz:
      return 2;
    case CheckComponent::xy:
      return 3;
    case CheckComponent::yz:
      return 4;
    case CheckComponent::xz:
      return 5;
    case CheckComponent::magnitude:
    case CheckComponent::von_mises:
    case CheckComponent::normal:
    case CheckComponent::value:
      return -1;
  }
  return -1;
}

}  // namespace mortise::input
