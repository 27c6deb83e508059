# The dog: a spine of five modules from tail (-2,0) to head (2,0), and four legs (method §3).
name dog
module tail  -2  0 pitch-y
module hip   -1  0 pitch-y
module belly  0  0 pitch-y
module chest  1  0 pitch-y
module head   2  0 pitch-y
module hl    -1  1 pitch-x
module hr    -1 -1 pitch-x
module fl     1  1 pitch-x
module fr     1 -1 pitch-x
