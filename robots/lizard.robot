# The lizard: a spine of eight modules along x from (-4,0) to (3,0), and four legs of two
# modules each at x = -2 (hind) and x = 1 (fore) (method §3). 16 modules.
name lizard
module sp0 -4 0 pitch-y
module sp1 -3 0 pitch-y
module sp2 -2 0 pitch-y
module sp3 -1 0 pitch-y
module sp4  0 0 pitch-y
module sp5  1 0 pitch-y
module sp6  2 0 pitch-y
module sp7  3 0 pitch-y
module hl1 -2  1 pitch-x
module hl2 -2  2 pitch-x
module hr1 -2 -1 pitch-x
module hr2 -2 -2 pitch-x
module fl1  1  1 pitch-x
module fl2  1  2 pitch-x
module fr1  1 -1 pitch-x
module fr2  1 -2 pitch-x
