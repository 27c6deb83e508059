# The caterpillar: six modules in a line along x, every hinge along y, so it moves by
# travelling waves of bending in the vertical plane (method §3). Forward and backward only.
name caterpillar
module k0 0 0 pitch-y
module k1 1 0 pitch-y
module k2 2 0 pitch-y
module k3 3 0 pitch-y
module k4 4 0 pitch-y
module k5 5 0 pitch-y
