name: "Véhicule"
? [mass_kg, x]
: 1
mass_kg: &m 10
mass_kg: *m
