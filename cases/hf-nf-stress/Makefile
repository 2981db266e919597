# hf-nf-stress: natural fractures at 60 deg, sigma_x = 10 MPa, sigma_y = 2, 4, 6, 8 MPa (README.md);
# the check runs the extremes, 2 and 8 MPa. Targets and variables: ../hfnf/hfnf.mk.
EXPECT := offset-falls
STRESS_Y := 2e6,4e6,6e6,8e6
CHECK_STRESS_Y := 2e6,8e6
include $(dir $(lastword $(MAKEFILE_LIST)))../hfnf/hfnf.mk
