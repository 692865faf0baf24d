# optimizer=coadapt under experiment=smoke: a tiny swarm on a few start states.
particles: 10
generations: 4
start_states: 8
