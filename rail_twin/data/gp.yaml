# Probabilistic twin (docs/twin.md, "Probabilistic twin"): hyperparameter search box of the
# Gaussian processes (standardised inputs and outputs) and the draws behind P(derailment).
signal_var_min:
  value: 1.0e-2
  unit: "-"
  source: "assumption: smallest signal variance searched (outputs are standardised to variance 1)"
  range: [1.0e-3, 1.0e-1]
signal_var_max:
  value: 1.0e+2
  unit: "-"
  source: "assumption: largest signal variance searched"
  range: [1.0e+1, 1.0e+3]
length_scale_min:
  value: 0.1
  unit: "-"
  source: "assumption: shortest ARD length scale searched (standardised inputs: 0.1 of a standard deviation)"
  range: [0.01, 0.5]
length_scale_max:
  value: 1.0e+3
  unit: "-"
  source: "assumption: longest ARD length scale searched (an input that does not matter)"
  range: [1.0e+2, 1.0e+4]
noise_var_min:
  value: 1.0e-8
  unit: "-"
  source: "assumption: smallest noise variance searched (nearly interpolating)"
  range: [1.0e-10, 1.0e-6]
noise_var_max:
  value: 1.0
  unit: "-"
  source: "assumption: largest noise variance searched (all of the output variance)"
  range: [0.5, 2.0]
maxiter:
  value: 150
  unit: "-"
  source: "assumption: L-BFGS-B iterations of the polished start per output"
  range: [50, 500]
  integer: true
  limits: [1, 10000]
screen_iter:
  value: 15
  unit: "-"
  source: "assumption: L-BFGS-B iterations of every start before the best one is polished (in a 400-sample synthetic fit every start either reached the optimum of the best start, to 2e-3 in log likelihood, or fell into the all-noise optimum within 12 iterations: 4 of 60 starts)"
  range: [5, 50]
  integer: true
  limits: [1, 10000]
cv_folds:
  value: 5
  unit: "-"
  source: "assumption: folds of the cross-validation that calibrates the predictive std and the error correlation (0: no calibration)"
  range: [3, 10]
  integer: true
  limits: [0, 100]
cv_maxiter:
  value: 20
  unit: "-"
  source: "assumption: L-BFGS-B iterations per fold and output, warm-started at the full-data hyperparameters"
  range: [5, 100]
  integer: true
  limits: [1, 10000]
n_draws:
  value: 4096
  unit: "-"
  source: "assumption: scrambled Sobol draws of the 12-variate predictive distribution (standard error of P below 0.8 %)"
  range: [1024, 65536]
  integer: true
  limits: [64, 1048576]
