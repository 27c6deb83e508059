# The snake: six modules in a line along x, alternating pitch (hinge along y) and rolled
# (hinge vertical, a yaw joint), so it can both lift and swing (method §3). Line-shaped: it
# has forward and backward primitives only.
name snake
module n0 0 0 pitch-y
module n1 1 0 rolled
module n2 2 0 pitch-y
module n3 3 0 rolled
module n4 4 0 pitch-y
module n5 5 0 rolled
