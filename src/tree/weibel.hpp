#pragma once
/// Weibel (1963), "Morphometry of the Human Lung", symmetric model A (regular dichotomy, lungs at about
/// 3/4 TLC): mean airway diameter and length per generation, as commonly tabulated. Same numbers as
/// data/reference/morphometry_weibel_A.csv (Weibel 1963, Morphometry of the Human Lung, table). Generation 0 = trachea;
/// 16 = terminal bronchioles; 2^z airways in generation z.
#include <array>

namespace lungdose::tree {

struct WeibelGeneration {
  int generation;
  double diameter;  ///< [m]
  double length;    ///< [m]
};

inline constexpr std::array<WeibelGeneration, 24> kWeibelA{{
    {0, 18.0e-3, 120.0e-3}, {1, 12.2e-3, 47.6e-3},  {2, 8.3e-3, 19.0e-3},   {3, 5.6e-3, 7.6e-3},
    {4, 4.5e-3, 12.7e-3},   {5, 3.5e-3, 10.7e-3},   {6, 2.8e-3, 9.0e-3},    {7, 2.3e-3, 7.6e-3},
    {8, 1.86e-3, 6.4e-3},   {9, 1.54e-3, 5.4e-3},   {10, 1.30e-3, 4.6e-3},  {11, 1.09e-3, 3.9e-3},
    {12, 0.95e-3, 3.3e-3},  {13, 0.82e-3, 2.7e-3},  {14, 0.74e-3, 2.3e-3},  {15, 0.66e-3, 2.0e-3},
    {16, 0.60e-3, 1.65e-3}, {17, 0.54e-3, 1.41e-3}, {18, 0.50e-3, 1.17e-3}, {19, 0.47e-3, 0.99e-3},
    {20, 0.45e-3, 0.83e-3}, {21, 0.43e-3, 0.70e-3}, {22, 0.41e-3, 0.59e-3}, {23, 0.41e-3, 0.50e-3},
}};

/// Weibel A diameter [m] of generation z (clamped to 0..23).
inline double weibel_diameter(int z) { return kWeibelA[z < 0 ? 0 : (z > 23 ? 23 : z)].diameter; }
/// Weibel A length [m] of generation z (clamped to 0..23).
inline double weibel_length(int z) { return kWeibelA[z < 0 ? 0 : (z > 23 ? 23 : z)].length; }

}  // namespace lungdose::tree
