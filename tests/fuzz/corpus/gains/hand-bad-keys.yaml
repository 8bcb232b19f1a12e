name: "ÿ"
{k_x_per_s: 1}: 2
k_x_per_s: 1
k_x_per_s: 2
