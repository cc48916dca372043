/*
 * This file contains the opening of user-named files (file.h): O_NONBLOCK
 * so that neither a FIFO nor a device can stall the open, fstat before
 * the first read.
 */
#include <errno.h>
#include <fcntl.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include "file.h"

FILE *file_open_regular(const char *path, const char **why)
{
	struct stat st = {0};
	FILE *f;
	int fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY), flags;

	if (fd < 0) {
		*why = strerror(errno);
		return NULL;
	}
	if (fstat(fd, &st) || !S_ISREG(st.st_mode)) {
		*why = S_ISDIR(st.st_mode) ? "is a folder" : FILE_NOT_REGULAR;
		close(fd);
		return NULL;
	}
	if ((flags = fcntl(fd, F_GETFL)) < 0 || fcntl(fd, F_SETFL, flags & ~O_NONBLOCK) < 0 ||
	    !(f = fdopen(fd, "rb"))) {
		*why = strerror(errno);
		close(fd);
		return NULL;
	}
	return f;
}

FILE *file_create_regular(const char *path, const char **why)
{
	struct stat st = {0};
	FILE *f;
	int fd = open(path, O_WRONLY | O_CREAT | O_NONBLOCK | O_CLOEXEC | O_NOCTTY, 0666), flags;

	if (fd < 0) {
		*why = errno == EISDIR ? "is a folder" : strerror(errno);
		return NULL;
	}
	/* truncated only once known to be a file */
	if (fstat(fd, &st) || !S_ISREG(st.st_mode)) {
		*why = FILE_NOT_REGULAR;
		close(fd);
		return NULL;
	}
	if (ftruncate(fd, 0) || (flags = fcntl(fd, F_GETFL)) < 0 ||
	    fcntl(fd, F_SETFL, flags & ~O_NONBLOCK) < 0 || !(f = fdopen(fd, "w"))) {
		*why = strerror(errno);
		close(fd);
		return NULL;
	}
	return f;
}

int file_kind(const char *path, const char **why)
{
	struct stat st;

	if (stat(path, &st)) {
		*why = strerror(errno);
		return -1;
	}
	if (S_ISDIR(st.st_mode))
		return 'd';
	if (S_ISREG(st.st_mode))
		return 'f';
	*why = FILE_NOT_REGULAR;
	return -1;
}
