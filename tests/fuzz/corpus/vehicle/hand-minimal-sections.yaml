name: minimal
mass_kg: 100
