/*
 * file.h - opening a file a user named without being stalled by it.
 *
 * A FIFO without a writer blocks open(2) for ever, a device or a socket
 * reads what it likes: a file named on the command line (a problem, a
 * scenario, a measured test) is opened with O_NONBLOCK, checked with
 * fstat(2) to be a regular file, and only then made blocking again.
 */
#ifndef CRASHPULSE_FILE_H
#define CRASHPULSE_FILE_H

#include <stdio.h>

/* The message file_open_regular and file_kind give for anything that is
 * neither a regular file nor a folder. */
#define FILE_NOT_REGULAR "not a regular file (a FIFO, a device or a socket is refused)"

/* path opened for reading ("rb") if it is a regular file; NULL otherwise,
 * with *why (static text) the reason: strerror(errno), "is a folder", or
 * FILE_NOT_REGULAR.  Never blocks on the open. */
FILE *file_open_regular(const char *path, const char **why);

/* path opened for writing ("w": created 0666 less the umask, truncated) if
 * it is, or becomes, a regular file; NULL otherwise, with *why as
 * file_open_regular's (a FIFO without a reader fails at once, one with a
 * reader and a device are refused, nothing is written to them). */
FILE *file_create_regular(const char *path, const char **why);

/* What path is, without opening it: 'f' a regular file, 'd' a folder, or
 * -1 with *why (static text): strerror(errno) or FILE_NOT_REGULAR. */
int file_kind(const char *path, const char **why);

#endif
