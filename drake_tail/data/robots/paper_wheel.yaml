# The paper's reaction wheel (section VI.A): 2 kg, radius 0.25 m (I1 = m1 rho^2 = 0.125 kg m^2),
# on a hinge 0.4 m behind the CoM of a 40 kg body of pitch inertia 2 kg m^2. Ideal actuator.
body: {m0: 40.0, I0: 2.0}
appendage: {type: wheel, m1: 2.0, rho: 0.25, r: 0.4}
