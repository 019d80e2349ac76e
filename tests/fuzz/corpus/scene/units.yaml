units: [1 kg/(m s^2), 2 kPa, 3 N/m^2, 4 mPa s, 5 1/min, 6 %, 7 µm, 8 m^-2, 9 ((m)), 10 m^13, 11 /, 12 m*s*kg/s]
