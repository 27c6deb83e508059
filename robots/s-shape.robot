# The S: nine modules in an S (method §3). Straight runs pitch across their run (a run along x
# is pitch-y, a run along y pitch-x); the corners (0,0), (0,2) and (2,2) are pitch-y.
name s-shape
module s0 2 0 pitch-y
module s1 1 0 pitch-y
module s2 0 0 pitch-y
module s3 0 1 pitch-x
module s4 0 2 pitch-y
module s5 1 2 pitch-y
module s6 2 2 pitch-y
module s7 2 3 pitch-x
module s8 2 4 pitch-x
