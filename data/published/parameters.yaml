# Non-dimensional parameters stated by the paper, section "Dynamic Analysis Under Different
# Backlash Functions", parameter table (transcribed as printed). Keys are the project's names;
# `symbol` is the paper's symbol. Nothing else in the project retypes these values.
source: >-
  Impact of Gear Backlash Function on the Dynamic Behavior of Helical Gear Transmission Systems,
  section "Dynamic Analysis Under Different Backlash Functions", table of non-dimensional parameters
parameters:
  k33:  {value: 1.0,  symbol: "k_33",  description: "Average mesh stiffness ratio"}
  k:    {value: 0.2,  symbol: "k",     description: "Stiffness fluctuation coefficient"}
  f_m:  {value: 0.1,  symbol: "f_m",   description: "Mean force"}
  xi11: {value: 0.02, symbol: "xi_11", description: "Axial damping ratio, pinion"}
  xi22: {value: 0.02, symbol: "xi_22", description: "Axial damping ratio, gear"}
  xi33: {value: 0.05, symbol: "xi_33", description: "Mesh damping ratio"}
  k11:  {value: 1.1,  symbol: "k_11",  description: "Axial stiffness ratio, pinion"}
  k22:  {value: 1.1,  symbol: "k_22",  description: "Axial stiffness ratio, gear"}
  b:    {value: 1.0,  symbol: "b",     description: "Normalized backlash (half of the total backlash)"}
