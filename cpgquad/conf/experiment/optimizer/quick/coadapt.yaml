# optimizer=coadapt under experiment=quick: a smaller swarm so a search costs seconds, not a minute.
particles: 50
generations: 20
