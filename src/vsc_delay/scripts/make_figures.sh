#!/usr/bin/env bash
# Regenerates the figures of doc/ (README) with vsc_stability: CSV and PNG for Figs. 2-3, 5-7,
# 8-11 of paper 003. usage: make_figures.sh [OUTDIR] (default: the package's doc/)
set -euo pipefail
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
OUT="${1:-$HERE/doc}"
mkdir -p "$OUT"
VS="${VSC_STABILITY:-rosrun vsc_delay vsc_stability}"
US="$HERE/config/vsc_understeer.yaml"
OS="$HERE/config/vsc_oversteer.yaml"
# Figs. 2, 3: completely linearised model, u = 35 m/s
$VS chart --params "$US" --speed 35 --linear --delay 0.2 --kv -3:3:300 --kr -10:30:300 --out "$OUT/fig2c_us_linear_tau0.2.csv" --png "$OUT/fig2c_us_linear_tau0.2.png"
$VS chart --params "$OS" --speed 35 --linear --delay 0.2 --kv -1.5:2:300 --kr -4:18:300 --out "$OUT/fig3c_os_linear_tau0.2.csv" --png "$OUT/fig3c_os_linear_tau0.2.png"
$VS chart --params "$OS" --speed 35 --linear --delay 0.5 --kv -1:0.3:300 --kr 5:14:300 --out "$OUT/fig3e_os_linear_tau0.5.csv" --png "$OUT/fig3e_os_linear_tau0.5.png"
# Figs. 5, 6: non-linear model with decay-rate levels
$VS chart --params "$US" --speed 15 --steer 0.2 --delay 0.2 --kv -1.5:1:300 --kr -3:8:300 --zeta 1,2,3,4 --out "$OUT/fig5b_us_tau0.2.csv" --png "$OUT/fig5b_us_tau0.2.png"
$VS chart --params "$OS" --speed 15 --steer 0.07 --delay 0.2 --kv -1:2:300 --kr -3:8:300 --zeta 2,4,6 --out "$OUT/fig6b_os_tau0.2.csv" --png "$OUT/fig6b_os_tau0.2.png"
# Fig. 7: zeta_max versus tau
$VS zeta-curve --params "$US" --speed 15 --steer 0.2 --tau 0.02:1.2:60 --out "$OUT/fig7_us_zeta_curve.csv" --png "$OUT/fig7_us_zeta_curve.png" --json
$VS zeta-curve --params "$OS" --speed 15 --steer 0.07 --tau 0.02:1.2:60 --out "$OUT/fig7_os_zeta_curve.csv" --png "$OUT/fig7_os_zeta_curve.png" --json
# Fig. 8: time histories after the section 5.3 perturbations at the decay-rate optimum
$VS simulate --params "$US" --speed 15 --steer 0.2 --delay 0.2 --gains -0.2733,1.2918 --initial -0.8985,0.4233 --duration 6 --out "$OUT/fig8a_us_sim.csv" --png "$OUT/fig8a_us_sim.png" --json
# Figs. 9, 10: delayed phase planes
$VS phase-plane --params "$US" --speed 15 --steer 0.2 --delay 0.2 --gains 0,0 --beta -0.4:0.4:20 --yaw -0.4:1.4:20 --out "$OUT/fig9a_us_uncontrolled.csv" --png "$OUT/fig9a_us_uncontrolled.png"
$VS phase-plane --params "$US" --speed 15 --steer 0.2 --delay 0.2 --gains -0.2733,1.2918 --beta -0.4:0.4:20 --yaw -0.4:1.4:20 --out "$OUT/fig9d_us_zeta_opt.csv" --png "$OUT/fig9d_us_zeta_opt.png"
$VS phase-plane --params "$OS" --speed 15 --steer 0.07 --delay 0.2 --gains 0,0 --beta -0.4:0.4:20 --yaw -0.8:1.2:20 --out "$OUT/fig10a_os_uncontrolled.csv" --png "$OUT/fig10a_os_uncontrolled.png"
$VS phase-plane --params "$OS" --speed 15 --steer 0.07 --delay 0.2 --gains 0.1414,0.9940 --beta -0.4:0.4:20 --yaw -0.8:1.2:20 --out "$OUT/fig10d_os_zeta_opt.csv" --png "$OUT/fig10d_os_zeta_opt.png"
# Fig. 11: global-stability map, understeer, tau = 0.2 s
$VS global-map --params "$US" --speed 15 --steer 0.2 --delay 0.2 --kv -1:0.6:120 --kr -1:5:120 --out "$OUT/fig11_us_global.csv" --png "$OUT/fig11_us_global.png" --json
