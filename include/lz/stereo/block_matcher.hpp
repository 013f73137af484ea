#pragma once
// cv::StereoBM behind the StereoMatcher interface. Valid = BM's own acceptance (texture,
// uniqueness, speckle) and disparity >= min_disparity.
//
// Striped: an image of at least 2 * kMinStripeRows rows is cut into horizontal stripes (each with
// block_size / 2 + 1 rows of overlap on either side), matched as separate StereoBM calls in one
// lz::parallelFor (lz/core/parallel_for.hpp), joined, and speckle-filtered whole, which gives exactly
// the disparity of one StereoBM call on the whole image. Why: StereoBM sizes its own parallel loop
// by width x disparities (OpenCV 4.6: 8e6 / (width * ndisp) rows per stripe), so a 640-wide coarse
// pass is one task and a 500-wide region crop two; when another node holds the other core (the
// homography beside the match), that loop runs serially. More, smaller tasks let the TBB workers
// share them, and lz::parallelFor keeps them parallel where cv::parallel_for_ would run the whole
// call on one thread because another node's OpenCV loop is running.
#include <opencv2/calib3d.hpp>
#include <vector>

#include "lz/stereo/matcher.hpp"

namespace lz::stereo {

class BlockMatcher : public StereoMatcher {
 public:
  explicit BlockMatcher(const MatcherConfig& cfg);
  Disparity compute(const cv::Mat& left, const cv::Mat& right) override;
  Disparity computeBand(const cv::Mat& left, const cv::Mat& right, int min_disp, int num_disp) override;
  Disparity computeWindow(const cv::Mat& left, const cv::Mat& right, int min_disp, int num_disp) override;
  bool supportsBand() const override { return true; }
  std::string name() const override { return "bm"; }
  /// The configured OpenCV matcher (shared, e.g. as the base of a WLS filter).
  cv::Ptr<cv::StereoBM> cvMatcher() const { return bm_; }

  /// Stripes have at least this many rows of their own (the overlap is on top of it).
  static constexpr int kMinStripeRows = 48;
  /// At most this many stripes per call.
  static constexpr int kMaxStripes = 8;
  /// The stripe count for an image of this many rows (1 = one StereoBM call on the whole image).
  static int stripesFor(int rows);

 private:
  /// strip: columns on the left left invalid (< 0: the configured range's).
  Disparity run(const cv::Mat& left, const cv::Mat& right, int min_disp, int num_disp, int strip = -1);
  MatcherConfig cfg_;
  cv::Ptr<cv::StereoBM> bm_;
  std::vector<cv::Ptr<cv::StereoBM>> stripe_bm_;  // one per stripe (StereoBM keeps per-call buffers), speckle off
  std::vector<cv::Mat> stripe_raw_;               // each stripe's CV_16S output, overlap included
  cv::Mat raw_;                                   // CV_16S scratch: the whole image's fixed-point disparity
  cv::Mat speckle_buf_;                           // cv::filterSpeckles' scratch
};

}  // namespace lz::stereo
