# Lumen detector (src/vision, vision::FromConfig): the paper's darkest-region segmentation
# (after Wang et al. 2014), with an adaptive threshold instead of the authors' fixed 0.1 grey.
# Grey levels are 0-255 after RGB -> grey (OpenCV weights 0.299, 0.587, 0.114).
crop_diameter: 1.0      # fraction of the image width; the paper's circular crop, removes the vignette
blur_px_at_128: 3.0     # px at 128 wide (scaled with width), box blur so texture and noise do not split the lumen
dark_percentile: 0.02    # -, quantile of the crop's grey levels taken as its dark end (ours; robust to a few black pixels)
threshold_rel: 0.3       # -, threshold = dark end + this x (crop mean - dark end): adapts to exposure and to a dim, not black, lumen (ours)
threshold_min: 8.0      # grey, lower clamp of the threshold (ours; a nearly black frame still segments its darkest part)
threshold_max: 40.0     # grey, upper clamp: a lumen is dark in absolute terms (authors: fixed 0.1 = 25.5 grey)
min_area: 0.012         # fraction of the crop's area; authors: > 100 px at 84x84 = 1.8% of the crop, ours a bit lower for far lumens
max_contrast: 0.6       # -, region mean grey must be below this x the rest of the crop's mean (the "distinct" test, ours; 0.5 missed the dim lumen round a bend: an oracle steering C0 with the paper's insertion rule stalled at 12%, with 0.6 it got to 78%)
