# Small programs: the README's example and the sample-scene generator.
