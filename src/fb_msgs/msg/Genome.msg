# A neuro-controller genome, directly encoded as in the paper (Table 1: 55 real values).
# Gene order (fb_controller.genome): 48 input->hidden weights (16 inputs x 3 hidden, input-major),
# then 6 hidden->output weights (3 hidden x 2 outputs, hidden-major), then the output slope.
# Weights are dimensionless; gene bounds are documented in fb_controller's README.
float64[] genes
