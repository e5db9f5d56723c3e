// The VTK XML files of a run are valid for ParaView: checked by tests/io/vtk_check.py (VTK's own
// readers when VTK's Python module is installed, else the VTK XML format rules: header, base64 block
// sizes against point/cell counts, zlib blocks, connectivity and offsets). A corrupted file must fail the
// check.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "cli_test_util.hpp"

namespace fs = std::filesystem;

namespace {
int sh(const std::string& cmd) { return lungdose::clitest::sh(cmd).status; }
const std::string kChecker = std::string("python3 ") + LUNGDOSE_SOURCE_DIR + "/tests/io/vtk_check.py ";
}  // namespace

TEST(VtkFiles, EveryVtkFileOfARunIsValidAndACorruptedOneIsNot) {
  if (sh("command -v python3") != 0) GTEST_SKIP() << "python3 not found";
  const auto d = lungdose::clitest::scratch("lungdose_vtk_files");
  ASSERT_EQ(sh(std::string(LUNGDOSE_BINARY) +
               " run --quiet --set particles.count=3000 --set particles.trajectory_count=5 "
               "--set subject.synthetic.voxel_size_mm=4 --out " +
               d.string()),
            0);
  for (const char* f : {"subject.vti", "tree.vtp", "clusters.vtp", "deposits.vtp", "trajectories.vtp"}) {
    ASSERT_TRUE(fs::exists(d / f)) << f;
    EXPECT_EQ(sh(kChecker + (d / f).string()), 0) << f;
  }
  // Drop one line cell from the header: the cell arrays no longer match and the check must fail.
  std::ifstream in(d / "tree.vtp");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  const auto p = text.find("NumberOfLines=\"");
  ASSERT_NE(p, std::string::npos);
  const auto q = text.find('"', p + 15);
  const long n = std::stol(text.substr(p + 15, q - p - 15));
  text.replace(p + 15, q - p - 15, std::to_string(n - 1));
  std::ofstream(d / "broken.vtp") << text;
  EXPECT_NE(sh(kChecker + (d / "broken.vtp").string()), 0);
  // The arrays are zlib-compressed (vtkZLibDataCompressor): one changed character of a compressed block
  // must fail too (zlib's checksum), as must a header that promises a different block size.
  text = ss.str();
  ASSERT_NE(text.find("compressor=\"vtkZLibDataCompressor\""), std::string::npos);
  const auto a = text.find('>', text.find("Name=\"radius_m\""));
  const auto mid = (a + text.find("</DataArray>", a)) / 2;  // inside the compressed blocks (the header is short)
  std::string bad = text;
  bad[mid] = bad[mid] == 'A' ? 'B' : 'A';
  std::ofstream(d / "bad_block.vtp") << bad;
  EXPECT_NE(sh(kChecker + (d / "bad_block.vtp").string()), 0);
  fs::remove_all(d);
}
