#include "tree/distance_map.hpp"

#include <itkImage.h>
#include <itkSignedMaurerDistanceMapImageFilter.h>

#include <algorithm>
#include <cstring>

#include "core/error.hpp"

namespace lungdose::tree {

std::vector<float> distance_to_outside(const std::vector<std::uint8_t>& inside, const std::array<int, 3>& size,
                                       const Vec3& spacing) {
  const std::size_t n = std::size_t(size[0]) * std::size_t(size[1]) * std::size_t(size[2]);
  LD_ASSERT(inside.size() == n, "mask has {} voxels, size {}x{}x{}", inside.size(), size[0], size[1], size[2]);
  LD_ASSERT(std::find(inside.begin(), inside.end(), std::uint8_t(0)) != inside.end(), "mask has no outside voxel");
  using Mask = itk::Image<std::uint8_t, 3>;
  using Distance = itk::Image<float, 3>;
  auto img = Mask::New();
  Mask::RegionType region;
  Mask::SpacingType sp;
  for (unsigned a = 0; a < 3; ++a) {
    region.SetIndex(a, 0);
    region.SetSize(a, std::size_t(size[a]));
    sp[a] = spacing[int(a)];  // metres: ITK only scales by it
  }
  img->SetRegions(region);
  img->SetSpacing(sp);
  img->Allocate();
  // ITK's buffer order (i fastest) is ImageGeometry's; inside -> 1, outside -> 0.
  std::uint8_t* buf = img->GetBufferPointer();
  for (std::size_t v = 0; v < n; ++v) buf[v] = inside[v] ? 1 : 0;
  // The filter measures from the boundary of its "object" (the voxels that differ from its background
  // value). Declaring the inside as background makes the object the outside voxels, its boundary the
  // outside voxels next to the inside, and the value at an inside voxel the exact distance to the
  // nearest outside voxel centre (positive: inside lies outside the object).
  auto f = itk::SignedMaurerDistanceMapImageFilter<Mask, Distance>::New();
  f->SetInput(img);
  f->SetBackgroundValue(1);
  f->SetInsideIsPositive(false);
  f->SetSquaredDistance(false);
  f->SetUseImageSpacing(true);
  f->Update();
  const float* d = f->GetOutput()->GetBufferPointer();
  std::vector<float> out(n);
  for (std::size_t v = 0; v < n; ++v) out[v] = inside[v] ? std::max(d[v], 0.0f) : 0.0f;
  return out;
}

}  // namespace lungdose::tree
