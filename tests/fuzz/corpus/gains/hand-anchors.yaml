name: &n "anchored"
source: *n
k_x_per_s: &k 0.5
k_y_per_s: *k
