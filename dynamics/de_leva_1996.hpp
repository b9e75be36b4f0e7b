#pragma once
/// @file de_leva_1996.hpp
/// Segment inertia parameters of young adult women and men, Table 4 of
///   de Leva P. (1996) Adjustments to Zatsiorsky-Seluyanov's segment inertia parameters.
///   J Biomech 29(9):1223-1230.
/// Masses in percent of body mass, centres of mass in percent of the segment's length from its
/// proximal end, radii of gyration in percent of the segment's length (sagittal, transverse,
/// longitudinal axes, the paper's columns). The reference subjects: women 61.9 kg, 1.735 m; men
/// 73.0 kg, 1.741 m. The head is VERT-CERV, the trunk parts UPT (CERV-XYPH), MPT (XYPH-OMPH), LPT
/// (OMPH-MIDH), the foot HEEL-TTIP, the hand WJC-MET3.

#include <array>
#include <string_view>

namespace predyn::de_leva {

enum class Sex { Female = 0,
                 Male = 1 };

/// One segment's parameters for one sex.
struct SegmentParameters {
  double length_mm;         ///< of the reference subject
  double mass_percent;      ///< of body mass
  double com_percent;       ///< of the length, from the proximal end
  std::array<double, 3> r;  ///< radii of gyration, percent of the length: sagittal, transverse, longitudinal
};

/// A segment of Table 4, for women [0] and men [1].
struct SegmentRow {
  std::string_view name;
  std::array<SegmentParameters, 2> by_sex;
};

inline constexpr double kReferenceMassKg[2] = {61.9, 73.0};
inline constexpr double kReferenceStatureM[2] = {1.735, 1.741};

// clang-format off
inline constexpr std::array<SegmentRow, 10> kTable4{{
  //                 women: length, mass, com, {r_sag, r_trans, r_long}        men
  {"head",        {{{243.7, 6.68, 48.41, {27.1, 29.5, 26.1}}, {242.9, 6.94, 50.02, {30.3, 31.5, 26.1}}}}},
  {"upper_trunk", {{{142.5, 15.45, 20.77, {74.6, 50.2, 71.8}}, {170.7, 15.96, 29.99, {71.6, 45.4, 65.9}}}}},
  {"mid_trunk",   {{{205.3, 14.65, 45.12, {43.3, 35.4, 41.5}}, {215.5, 16.33, 45.02, {48.2, 38.3, 46.8}}}}},
  {"lower_trunk", {{{181.5, 12.47, 49.20, {43.3, 40.2, 44.4}}, {145.7, 11.17, 61.15, {61.5, 55.1, 58.7}}}}},
  {"upper_arm",   {{{275.1, 2.55, 57.54, {27.8, 26.0, 14.8}}, {281.7, 2.71, 57.72, {28.5, 26.9, 15.8}}}}},
  {"forearm",     {{{264.3, 1.38, 45.59, {26.1, 25.7, 9.4}}, {268.9, 1.62, 45.74, {27.6, 26.5, 12.1}}}}},
  {"hand",        {{{78.0, 0.56, 74.74, {53.1, 45.4, 33.5}}, {86.2, 0.61, 79.00, {62.8, 51.3, 40.1}}}}},
  {"thigh",       {{{368.5, 14.78, 36.12, {36.9, 36.4, 16.2}}, {422.2, 14.16, 40.95, {32.9, 32.9, 14.9}}}}},
  {"shank",       {{{432.3, 4.81, 44.16, {27.1, 26.7, 9.3}}, {434.0, 4.33, 44.59, {25.5, 24.9, 10.3}}}}},
  {"foot",        {{{228.3, 1.29, 40.14, {29.9, 27.9, 13.9}}, {258.1, 1.37, 44.15, {25.7, 24.5, 12.4}}}}},
}};
// clang-format on

/// The row of a segment name of kTable4, nullptr when there is none.
inline const SegmentRow* find_segment(std::string_view name) {
  for (const SegmentRow& row : kTable4)
    if (row.name == name) return &row;
  return nullptr;
}

}  // namespace predyn::de_leva
