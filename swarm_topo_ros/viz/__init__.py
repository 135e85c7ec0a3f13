"""Pictures of a whole run (pure: no rclpy).

- :mod:`.animation` - the animated run: arena and agents beside the Betti
  numbers over time and the current barcode, one frame per barcode, written
  with matplotlib's animation writers (GIF with Pillow, MP4 with ffmpeg);
- :mod:`.run_data` - what it draws, read from a run directory or a bag
  (ground-truth poses, or positions re-simulated from the run's seed and schedule).
"""
