source: "x"
cases:
  - {id: a, scenario: s.yaml, values: {RMS_e_L: 1, RMS_e_L: 2}}
  - {id: a, [x]: 1}
