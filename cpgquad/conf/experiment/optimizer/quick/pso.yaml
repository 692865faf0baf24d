# optimizer=pso under experiment=quick: 10 particles x 2 generations = 20 rollouts, as BO's 20.
particles: 10
generations: 2
