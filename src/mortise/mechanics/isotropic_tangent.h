#pragma once
// The solid element's tangent in closed form for laws whose C = dS/dE is Hooke's isotropic
// lambda 1 (x) 1 + 2 mu I_sym at every F (MaterialLaw::constant_isotropic_tangent: St
// Venant-Kirchhoff, linear elastic). Internal to solid_element.cpp; in a translation unit of its
// own so that it does not change the inlining of the generic kernel.
//
// Node i's displacement d gives dE = sym(F^T d g_i^T) (g_i = dN_i/dX), so
// d^T (B_i^T C B_j) e = lambda tr dE_i tr dE_j + 2 mu dE_i : dE_j with tr dE_i = d . h_i
// (h_i = F g_i) and 2 sym(a g_i^T) : sym(b g_j^T) = (a . b)(g_i . g_j) + (a . g_j)(b . g_i),
// a = F^T d, b = F^T e. With the geometric part the tangent block of the node pair (i, j) is
//   K_ij = sum_q w [lambda h_i h_j^T + mu h_j h_i^T + mu (g_i . g_j) F F^T + (g_i . S g_j) I].
// M = sum_q w h h^T (h: all nodes' h_i, 3n values) is one matrix product over the points, the
// multiples of F F^T and I are accumulated per pair (T), and K_ij = lambda M_ij + mu M_ij^T + T_ij
// at the end: about 20 multiply-adds per pair and point instead of ~60 for B_i^T C B_j.
// Small-strain laws: F = I in B and no geometric part.
//
// Use, for an N-node cell (N = 4, 8, 10, 20, 27): isotropic_tangent_start; per quadrature point
// isotropic_tangent_point into the next column of the batch, and after every
// SolidScratch::batch points isotropic_tangent_outer_products; at the end the outer products of
// the remaining columns and isotropic_tangent_finish. K (3N x 3N, row-major) starts zeroed.
#include "mortise/base/types.h"
#include "mortise/mechanics/material.h"
#include "mortise/mechanics/solid_element.h"

namespace mortise::mechanics {

/// Clears the pair accumulators T.
template <int N>
void isotropic_tangent_start(SolidScratch& s);

/// One quadrature point (gradients in s.dN_dX; F the kinematic F, I for small strain; S the
/// second Piola-Kirchhoff stress tensor, used only if !small_strain) into batch column `col`:
/// h_i = F g_i (s.H, times w_det in s.Hw) and the pair terms (g_i . g_j) w mu F F^T and
/// (g_i . w S g_j) I into s.T.
template <int N>
void isotropic_tangent_point(const Mat3& F, const Mat3& S, double w_det, double mu,
                             bool small_strain, int col, SolidScratch& s);

/// Upper triangle of K += Hw H^T over the first `cols` batch columns.
template <int N>
void isotropic_tangent_outer_products(double* K, int cols, const SolidScratch& s);

/// K from M (upper triangle, in K) and T: K_ij = lambda M_ij + mu M_ij^T + T_ij for every node
/// pair, and K_ji = K_ij^T.
template <int N>
void isotropic_tangent_finish(double* K, const SolidScratch& s, const LameParameters& lame);

}  // namespace mortise::mechanics
