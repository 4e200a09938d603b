# The paper's tail (section VI.A): a 0.5 kg point mass 0.5 m beyond a hinge 0.4 m behind the CoM of
# a 40 kg body of pitch inertia 2 kg m^2. The paper gives no motor: an ideal actuator.
body: {m0: 40.0, I0: 2.0}
appendage: {type: tail, m1: 0.5, l: 0.5, I1: 0.0, r: 0.4}
hinge: {q_min_deg: -100.0, q_max_deg: 100.0}
