# The cross: a centre module and four arms of two modules (method §3).
# Cells are x y (x is forward). pitch-y bends arms that leave along ±x, pitch-x along ±y.
# The centre is pitch-y: its ±y arms ride on its half A, its -x arm too, its +x arm on half B.
name cross
module c  0  0 pitch-y
module f1 1  0 pitch-y
module f2 2  0 pitch-y
module b1 -1 0 pitch-y
module b2 -2 0 pitch-y
module l1 0  1 pitch-x
module l2 0  2 pitch-x
module r1 0 -1 pitch-x
module r2 0 -2 pitch-x
