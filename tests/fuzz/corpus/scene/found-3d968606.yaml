u.i|s: [1 kk/(m$s^4), 1 kLs^2), 2 kP13,1m*]
