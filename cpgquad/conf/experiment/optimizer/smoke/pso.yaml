# optimizer=pso under experiment=smoke: 3 particles x 2 generations = 6 rollouts per search.
particles: 3
generations: 2
