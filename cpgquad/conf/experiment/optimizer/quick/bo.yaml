# optimizer=bo under experiment=quick: 10 random + 10 GP-UCB rollouts per search.
random_steps: 10
bo_steps: 10
batch_size: 2
