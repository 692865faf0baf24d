# optimizer=bo under experiment=smoke: 5 rollouts per search.
random_steps: 3
bo_steps: 2
batch_size: 1
